"""The ``atmexp`` command: a Hydra app that runs one configured task (``-m`` sweeps).

A job validates its config before any work, opens the solver of a sampling task (a device
connects and checks the job against its limits here, so a refused job leaves no run behind), opens
its MLflow run (a child of the sweep's parent run under ``-m``), runs the task ``task.name`` names
(:data:`atmexp.tasks.TASKS`), ends the run FINISHED or FAILED and closes the solver. User errors
(:class:`~atmexp.errors.UserError`) print one line and exit with code 2 in a single run; in a
sweep they, like any other failure, end that job's run as FAILED and the other jobs go on.
"""

from __future__ import annotations

import logging
import sys
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, OmegaConf

from atmexp.config import register_configs, register_resolvers, validate
from atmexp.errors import UserError
from atmexp.fingerprint import job_fingerprint
from atmexp.paths import config_dir, project_root

log = logging.getLogger("atmexp")

register_configs()
register_resolvers()


def _job_context() -> tuple[bool, Path | None, Path | None]:
    """(is multirun, sweep dir, job output dir)."""
    if not HydraConfig.initialized():
        return False, None, None
    hc = HydraConfig.get()
    multirun = hc.mode == RunMode.MULTIRUN
    return multirun, Path(hc.sweep.dir) if multirun else None, Path(hc.runtime.output_dir)


def run_job(cfg: DictConfig) -> dict | None:
    """Validate, record and run one job. Returns the task's metrics (None when it failed)."""
    multirun, sweep_dir, output_dir = _job_context()
    try:
        validate(cfg)
        error: UserError | None = None
    except UserError as exc:
        if not multirun:
            _exit_user_error(exc)
        error = exc

    fp = job_fingerprint(OmegaConf.to_container(cfg, resolve=True, throw_on_missing=False))
    if multirun and not cfg.get("force", False):
        done = _finished_in_sweep(sweep_dir, fp)
        if done is not None:
            log.info("job already FINISHED as run %s; skipped (+force=true reruns it)", done.info.run_id)
            return dict(done.data.metrics)
    settings = OmegaConf.to_object(cfg) if error is None else None
    solver = None
    if error is None and _samples(cfg.task.name):
        try:
            solver = open_solver(settings)
        except UserError as exc:
            if not multirun:
                _exit_user_error(exc)
            error = exc
    try:
        return _run_task(
            cfg, settings, solver, error, multirun=multirun, sweep_dir=sweep_dir, output_dir=output_dir, fingerprint=fp
        )
    finally:
        if solver is not None:
            solver.close()


def open_solver(settings):
    """The job's solver, opened (:meth:`atmexp.solvers.base.Solver.open`)."""
    from atmexp.solvers.base import SOLVERS

    solver = SOLVERS.get(settings.solver.name)(settings.solver, schedule=getattr(settings, "schedule", None))
    try:
        solver.open(embedding=getattr(settings, "embedding", None))
    except BaseException:
        solver.close()
        raise
    return solver


def _run_task(cfg, settings, solver, error, *, multirun, sweep_dir, output_dir, fingerprint) -> dict | None:
    rec = _open_run(
        cfg,
        sweep_dir=sweep_dir,
        output_dir=output_dir,
        fingerprint=fingerprint,
        device_kind=solver.device_kind if solver is not None else None,
    )
    if error is not None:
        log.error("invalid config: %s", error)
        rec.fail(error)
        return None
    try:
        from atmexp.tasks import TASKS

        extra = {"solver": solver} if solver is not None else {}
        result = TASKS.get(cfg.task.name)(settings, rec, **extra)
        rec.finish()  # waits for the run's queued writes (atmexp.tracking.deferred); raises a failed one
    except KeyboardInterrupt as exc:
        rec.fail(exc, status="KILLED")
        raise
    except UserError as exc:
        rec.fail(exc)
        if not multirun:
            _exit_user_error(exc)
        log.error("job failed: %s", exc)
        return None
    except Exception as exc:
        rec.fail(exc)
        if not multirun:
            raise
        log.exception("job failed")
        return None
    log.info("run %s FINISHED", rec.run_id)
    return result


def _finished_in_sweep(sweep_dir: Path | None, fp: str):
    from atmexp.tracking.sweep import finished_child, read_parent_ref

    ref = read_parent_ref(sweep_dir) if sweep_dir else None
    return finished_child(ref, fp) if ref else None


def _open_run(
    cfg: DictConfig,
    *,
    sweep_dir: Path | None,
    output_dir: Path | None,
    fingerprint: str,
    device_kind: str | None = None,
):
    from atmexp.tracking.deferred import DeferredRecorder
    from atmexp.tracking.names import job_run_name
    from atmexp.tracking.sweep import FINGERPRINT_TAG, read_parent_ref

    trk = cfg.get("tracking") or {}
    uri = None if OmegaConf.is_missing(trk, "uri") else trk.get("uri")
    hc = HydraConfig.get() if HydraConfig.initialized() else None
    task = str(OmegaConf.select(cfg, "task.name", default="?"))
    tags = {
        "task": task,
        FINGERPRINT_TAG: fingerprint,
        "encoding": str(OmegaConf.select(cfg, "encoding.name", default="?")),
    }
    if _samples(task):
        tags["device_kind"] = device_kind or device_kind_of(OmegaConf.select(cfg, "solver.name", default=None))
    run_name = trk.get("run_name")
    parent = read_parent_ref(sweep_dir) if sweep_dir else None
    if hc is not None:
        overrides = list(hc.overrides.task)
        tags["hydra_overrides"] = " ".join(overrides) or "(none)"
        fallback = task
        if hc.mode == RunMode.MULTIRUN:
            tags["hydra_job_num"] = str(hc.job.num)
            fallback = f"job {hc.job.num}"
        if not run_name:
            run_name = job_run_name(overrides, swept=parent.swept if parent else (), fallback=fallback)
    opening = dict(
        config=OmegaConf.to_container(cfg, resolve=True, throw_on_missing=False),
        config_yaml=OmegaConf.to_yaml(cfg, resolve=True),
        tracking_uri=uri,
        experiment=trk.get("experiment") or "atmexp",
        artifact_location=trk.get("artifact_location"),
        run_name=run_name,
        tags=tags,
        root=project_root(),
        parent=parent,
        hydra_dir=output_dir / ".hydra" if output_dir else None,
    )

    def open_run():
        from atmexp.tracking.job import open_job_run

        return open_job_run(**opening)

    # MLflow loads and opens the run while the job starts its first stage (about 2 s on 2 cores)
    return DeferredRecorder(open_run)


def _samples(task: str) -> bool:
    from atmexp.tasks import TASKS

    return task in TASKS and bool(TASKS.meta(task).get("samples"))


def device_kind_of(solver: str | None) -> str:
    """classical | simulated | qpu for a registered solver that opens no device, else unknown (a
    device's kind is known once it is connected: a QPU or an emulated one)."""
    from atmexp.solvers.base import SOLVERS

    if solver not in SOLVERS or SOLVERS.get(solver).opens_device:
        return "unknown"
    return SOLVERS.get(solver).device_kind


def _exit_user_error(exc: UserError) -> None:
    print(f"atmexp: error: {exc}", file=sys.stderr)
    sys.exit(2)


@hydra.main(version_base="1.3", config_path=str(config_dir()), config_name="config")
def _hydra_main(cfg: DictConfig) -> dict | None:
    return run_job(cfg)


def experiment_as_group(argv: list[str]) -> list[str]:
    """``+experiment=NAME`` as ``experiment=NAME``: ``experiment`` is a declared group of the root
    config (its defaults list says ``experiment: null``), so Hydra would refuse to append it; the
    old spelling still works, in a single run and in a ``-m`` sweep (``+experiment=a,b``) alike.

    >>> experiment_as_group(["-m", "+experiment=fig14_jf_sweep", "embedding.seed=0"])
    ['-m', 'experiment=fig14_jf_sweep', 'embedding.seed=0']
    """
    prefix = "+experiment="
    return [f"experiment={arg[len(prefix) :]}" if arg.startswith(prefix) else arg for arg in argv]


def main() -> None:
    sys.argv[1:] = experiment_as_group(sys.argv[1:])  # before Hydra parses the command line
    _hydra_main()


if __name__ == "__main__":
    main()
