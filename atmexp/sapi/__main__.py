"""``python -m atmexp.sapi``: serve emulated QPU solvers over the D-Wave Solver API.

    python -m atmexp.sapi --port 8765 --token local-secret
    python -m atmexp.sapi --port 0 --token t --solvers chimera_c16 --yield 0.99   # a free port

It prints ``atmexp.sapi: serving … at http://HOST:PORT/sapi/v2/`` once it listens (``--port 0``
picks a free port and prints it) and stops cleanly on Ctrl-C or SIGTERM.
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import os
import signal
import socket
import sys

from atmexp.sapi.solvers import MODELS, SOLVER_FIELDS


def _setting(text: str) -> tuple[str, object]:
    import yaml

    key, sep, value = text.partition("=")
    if not sep or not key:
        raise argparse.ArgumentTypeError(f"{text!r} is not KEY=VALUE")
    return key, yaml.safe_load(value)


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m atmexp.sapi",
        description=(
            "A local D-Wave Solver API service whose solvers are atmexp's QPU emulator. Point any Ocean "
            "client at it: DWaveSampler(endpoint='http://HOST:PORT/sapi/v2/', token=TOKEN)."
        ),
    )
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1)")
    p.add_argument("--port", type=int, default=8765, help="port (default 8765; 0 picks a free one)")
    p.add_argument(
        "--token",
        default=os.environ.get("ATMEXP_SAPI_TOKEN"),
        help="the API token clients must send (default: $ATMEXP_SAPI_TOKEN)",
    )
    p.add_argument(
        "--solvers",
        default=",".join(MODELS),
        help=f"comma-separated targets to offer (default all: {','.join(MODELS)})",
    )
    p.add_argument("--seed", type=int, default=0, help="seed of every problem's samples (default 0)")
    p.add_argument(
        "--yield",
        dest="yield_fraction",
        type=float,
        default=None,
        help="share of each chip's qubits that work, e.g. 0.99 (default: all)",
    )
    p.add_argument("--yield-seed", type=int, default=0, help="which qubits --yield removes (default 0)")
    p.add_argument(
        "--set",
        dest="settings",
        type=_setting,
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="an emulator setting (a field of atmexp.solvers.emulator.EmulatorSettings but the ranges "
        "and timing, which are each solver's own), repeatable",
    )
    p.add_argument("--log-level", default="info", choices=("debug", "info", "warning", "error"))
    return p


def _warm_up(solver) -> None:
    """Load (or compile, the first time on a machine) the emulator's kernel before listening, so
    that the first problem's answer does not wait for it."""
    import dimod

    u, v = solver.couplers[0]
    solver.sampler.sample(dimod.BinaryQuadraticModel({u: 0.1}, {(u, v): -1.0}, 0.0, "SPIN"), num_reads=2, seed=0)


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    if not args.token:
        print("atmexp.sapi: error: give --token TOKEN (or set ATMEXP_SAPI_TOKEN)", file=sys.stderr)
        return 2
    targets = [t.strip() for t in args.solvers.split(",") if t.strip()]
    settings = dict(args.settings)
    if args.yield_fraction is not None and not 0 < args.yield_fraction <= 1:
        print(f"atmexp.sapi: error: --yield={args.yield_fraction} must be in (0, 1]", file=sys.stderr)
        return 2
    logging.basicConfig(level=args.log_level.upper(), format="%(asctime)s %(name)s %(levelname)s: %(message)s")
    try:
        import uvicorn

        from atmexp.sapi.app import PREFIX, create_app
        from atmexp.sapi.solvers import make_solvers
        from atmexp.solvers.emulator import EmulatorSettings

        fixed = sorted(set(settings) & SOLVER_FIELDS)
        if fixed:
            raise ValueError(
                f"--set {fixed[0]}: each solver takes its ranges and timing from the device it "
                f"emulates ({', '.join(sorted(SOLVER_FIELDS))}); set another field"
            )
        EmulatorSettings(**settings)  # a bad --set fails here, with the field's name
        solvers = make_solvers(
            targets, settings=settings, seed=args.seed, yield_fraction=args.yield_fraction, yield_seed=args.yield_seed
        )
        for s in solvers:  # build the descriptions before listening
            _ = s.properties
        _warm_up(solvers[0])
        app = create_app(solvers, token=args.token, seed=args.seed)
    except (ValueError, TypeError) as exc:
        print(f"atmexp.sapi: error: {exc}", file=sys.stderr)
        return 2
    sock = socket.socket(socket.AF_INET6 if ":" in args.host else socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((args.host, args.port))
    except OSError as exc:
        print(f"atmexp.sapi: error: cannot listen on {args.host}:{args.port} ({exc.strerror})", file=sys.stderr)
        return 2
    host, port = sock.getsockname()[:2]
    names = ", ".join(s.name for s in solvers)
    print(f"atmexp.sapi: serving {names} at http://{host}:{port}{PREFIX}/ (emulated, not QPUs)", flush=True)
    config = uvicorn.Config(app, log_level=args.log_level, timeout_graceful_shutdown=2, lifespan="on")
    _server_class()(config).run(sockets=[sock])
    print("atmexp.sapi: stopped", flush=True)
    return 0


def _server_class():
    import uvicorn

    class Server(uvicorn.Server):
        """uvicorn's server, stopped by SIGINT or SIGTERM with exit code 0 (uvicorn re-raises the
        signal once it has shut down, which would end the process by the signal): the first signal
        shuts down gracefully, a second one at once."""

        @contextlib.contextmanager
        def capture_signals(self):
            def stop(signum, frame):
                if self.should_exit:
                    self.force_exit = True
                self.should_exit = True

            previous = {sig: signal.signal(sig, stop) for sig in (signal.SIGINT, signal.SIGTERM)}
            try:
                yield
            finally:
                for sig, handler in previous.items():
                    signal.signal(sig, handler)

    return Server


if __name__ == "__main__":
    sys.exit(main())
