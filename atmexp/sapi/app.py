"""The Solver API over HTTP (FastAPI): the routes dwave-cloud-client uses for a structured solver.

Under ``/sapi/v2/`` (the endpoint to give the client):

=======  ==============================  ====================================================
GET      ``solvers/remote/``             solver descriptions (``?filter=all,-status`` / ``none,+identity``)
GET      ``solvers/remote/{name}``       one solver's description
POST     ``problems/``                   submit a list of jobs, or one (body JSON, may be deflate-compressed)
GET      ``problems/?id=a,b&timeout=s``  statuses, waiting up to ``timeout`` s for one to finish (404
                                         for an unknown id)
GET      ``problems/?label=…``           the problems with that label (``status``, ``solver``,
                                         ``max_results`` filter too)
DELETE   ``problems/``                   cancel a JSON list of problem ids
GET      ``problems/{id}``               status, with the answer once COMPLETED
DELETE   ``problems/{id}``               cancel one problem
GET      ``problems/{id}/answer``        the answer; ``/info``: data, params, metadata; ``/messages``
=======  ==============================  ====================================================

Every request carries the token in ``X-Auth-Token``; a missing or wrong one gets HTTP 401 with a
JSON error body, as Leap answers (the client raises ``SolverAuthenticationError``). A success has
the media type and version the client checks (``application/vnd.dwave.sapi.…+json;
version=3.0.0``); an error has ``{"error_code", "error_msg"}``. Solver descriptions carry an ETag
with ``Cache-Control: no-cache``, so a client revalidates them on every use and sees a changed
working graph at once.
"""

from __future__ import annotations

import asyncio
import hashlib
import hmac
import time
import zlib
from collections.abc import Callable
from typing import Any

import orjson
from fastapi import FastAPI, Request
from fastapi.responses import Response

from atmexp.sapi.problems import ProblemStore
from atmexp.sapi.solvers import EmulatedSolver

PREFIX = "/sapi/v2"
VERSION = "3.0.0"
MAX_LONG_POLL_S = 60.0


def _media(kind: str) -> str:
    return f"application/vnd.dwave.sapi.{kind}+json; version={VERSION}"


def _json(obj: Any, kind: str, *, status: int = 200, headers: dict | None = None) -> Response:
    return Response(orjson.dumps(obj), status_code=status, media_type=_media(kind), headers=headers)


def _error(code: int, msg: str) -> Response:
    return Response(
        orjson.dumps({"error_code": code, "error_msg": msg}), status_code=code, media_type="application/json"
    )


def select_fields(obj: dict, spec: str | None) -> dict:
    """SAPI's field filter: ``all`` or ``none`` then ``+field`` / ``-field`` (dotted paths).

    >>> d = {"identity": {"name": "x"}, "status": "ONLINE", "properties": {"a": 1, "b": 2}}
    >>> select_fields(d, "none,+identity,+status")
    {'identity': {'name': 'x'}, 'status': 'ONLINE'}
    >>> select_fields(d, "all,-status,-properties.b")
    {'identity': {'name': 'x'}, 'properties': {'a': 1}}
    """
    if not spec:
        return obj
    parts = [p.strip() for p in spec.split(",") if p.strip()]
    out: dict = {} if parts and parts[0] == "none" else _copy(obj)
    for part in parts:
        if part in ("all", "none") or part[0] not in "+-":
            continue
        path = part[1:].split(".")
        if part[0] == "-":
            node = out
            for key in path[:-1]:
                node = node.get(key) if isinstance(node, dict) else None
            if isinstance(node, dict):
                node.pop(path[-1], None)
        else:
            src, dst = obj, out
            for key in path[:-1]:
                if not isinstance(src, dict) or key not in src:
                    break
                src, dst = src[key], dst.setdefault(key, {})
            else:
                if isinstance(src, dict) and path[-1] in src:
                    dst[path[-1]] = _copy(src[path[-1]])
    return out


def _copy(value: Any) -> Any:
    return {k: _copy(v) for k, v in value.items()} if isinstance(value, dict) else value


def create_app(solvers: list[EmulatedSolver], *, token: str, seed: int = 0) -> FastAPI:
    """The service: ``solvers`` behind ``token``; problems seeded from ``seed``."""
    store = ProblemStore(solvers, seed=seed)
    by_name = {s.name: s for s in solvers}
    app = FastAPI(
        title="atmexp Solver API (emulated QPUs)", docs_url=f"{PREFIX}/docs", openapi_url=f"{PREFIX}/openapi.json"
    )
    app.state.store = store
    app.router.add_event_handler("shutdown", store.close)

    @app.middleware("http")
    async def authenticate(request: Request, call_next: Callable):
        if request.url.path in (app.docs_url, app.openapi_url):
            return await call_next(request)
        given = request.headers.get("X-Auth-Token", "")
        if not hmac.compare_digest(given.encode(), token.encode()):
            return _error(401, "Invalid token or access denied.")
        return await call_next(request)

    def describe(solver: EmulatedSolver, spec: str | None) -> dict:
        return select_fields(solver.description(avg_load=store.load(solver.name)), spec)

    def cached(request: Request, obj: Any, kind: str) -> Response:
        body = orjson.dumps(obj)
        etag = '"' + hashlib.sha256(body).hexdigest()[:32] + '"'
        headers = {"ETag": etag, "Cache-Control": "no-cache"}
        if request.headers.get("If-None-Match") == etag:
            return Response(status_code=304, headers=headers)
        return Response(body, media_type=_media(kind), headers=headers)

    @app.get(PREFIX + "/solvers/remote/")
    @app.get(PREFIX + "/solvers/remote")
    def list_solvers(request: Request, filter: str | None = None):  # noqa: A002  (SAPI's name)
        return cached(request, [describe(s, filter) for s in solvers], "solver-definition-list")

    @app.get(PREFIX + "/solvers/remote/{name}/")
    @app.get(PREFIX + "/solvers/remote/{name}")
    def get_solver(request: Request, name: str, filter: str | None = None):  # noqa: A002
        solver = by_name.get(name)
        if solver is None:
            return _error(404, f"Solver {name!r} not found; available: {', '.join(by_name)}")
        return cached(request, describe(solver, filter), "solver-definition")

    async def long_poll(ids: list[str], timeout: float | None) -> None:
        """SAPI's long polling: until one of ``ids`` finishes or ``timeout`` s pass; awaited, so
        that waiting polls hold no worker thread."""
        if not timeout or not ids:
            return
        deadline = time.monotonic() + min(float(timeout), MAX_LONG_POLL_S)
        while not store.finished(ids) and time.monotonic() < deadline:
            await asyncio.sleep(0.02)

    @app.post(PREFIX + "/problems/")
    @app.post(PREFIX + "/problems")
    async def submit(request: Request):
        body = await request.body()
        if request.headers.get("Content-Encoding", "").lower() == "deflate":
            try:
                body = zlib.decompress(body)
            except zlib.error:
                try:
                    body = zlib.decompress(body, -zlib.MAX_WBITS)
                except zlib.error as exc:
                    return _error(400, f"request body is not deflate-compressed as its Content-Encoding says: {exc}")
        try:
            jobs = orjson.loads(body)
        except orjson.JSONDecodeError as exc:
            return _error(400, f"request body is not JSON: {exc}")
        if isinstance(jobs, dict):  # one job: its status alone, as SAPI answers
            return _json(store.submit(jobs), "problems")
        if not isinstance(jobs, list):
            return _error(400, "request body must be a job or a list of jobs")
        return _json([store.submit(job) for job in jobs], "problems")

    @app.get(PREFIX + "/problems/")
    @app.get(PREFIX + "/problems")
    async def statuses(
        id: str | None = None,
        timeout: float | None = None,
        label: str | None = None,  # noqa: A002
        status: str | None = None,
        solver: str | None = None,
        max_results: int = 1000,
    ):
        if id is None:
            return _json(store.search(label=label, status=status, solver=solver, max_results=max_results), "problems")
        ids = [i for i in id.split(",") if i]
        unknown = [i for i in ids if store.view(i) is None]
        if unknown:  # the client fails the whole poll on an error, as for any failed request
            return _error(404, f"problem {unknown[0]!r} not found")
        await long_poll(ids, timeout)
        return _json([store.view(i) for i in ids], "problems")

    @app.delete(PREFIX + "/problems/")
    @app.delete(PREFIX + "/problems")
    async def cancel_many(request: Request):
        try:
            ids = orjson.loads(await request.body())
        except orjson.JSONDecodeError as exc:
            return _error(400, f"request body is not a JSON list of problem ids: {exc}")
        if not isinstance(ids, list):
            return _error(400, "request body must be a JSON list of problem ids")
        return _json([store.cancel(str(i)) for i in ids], "problems")

    def _missing(problem_id: str) -> Response:
        return _error(404, f"problem {problem_id!r} not found")

    @app.get(PREFIX + "/problems/{problem_id}/")
    @app.get(PREFIX + "/problems/{problem_id}")
    async def get_problem(problem_id: str, timeout: float | None = None):
        await long_poll([problem_id], timeout)
        view = store.view(problem_id, "answer")
        return _missing(problem_id) if view is None else _json(view, "problem")

    @app.delete(PREFIX + "/problems/{problem_id}/")
    @app.delete(PREFIX + "/problems/{problem_id}")
    def cancel_one(problem_id: str):
        result = store.cancel(problem_id)
        if "error_code" in result:
            return _error(result["error_code"], result["error_msg"])
        return _json(result, "problem")

    @app.get(PREFIX + "/problems/{problem_id}/answer/")
    @app.get(PREFIX + "/problems/{problem_id}/answer")
    def get_answer(problem_id: str):
        view = store.view(problem_id, "status")
        if view is None:
            return _missing(problem_id)
        answer = store.view(problem_id, "answer_only")
        if answer is None:
            return _error(404, f"problem {problem_id!r} has no answer (status {view['status']})")
        return _json({"answer": answer}, "problem-answer")

    @app.get(PREFIX + "/problems/{problem_id}/info/")
    @app.get(PREFIX + "/problems/{problem_id}/info")
    def get_info(problem_id: str):
        view = store.view(problem_id, "info")
        return _missing(problem_id) if view is None else _json(view, "problem-data")

    @app.get(PREFIX + "/problems/{problem_id}/messages/")
    @app.get(PREFIX + "/problems/{problem_id}/messages")
    def get_messages(problem_id: str):
        view = store.view(problem_id, "messages")
        return _missing(problem_id) if view is None else _json(view, "problem-message")

    @app.api_route(PREFIX + "/{path:path}", methods=["GET", "POST", "PUT", "DELETE", "PATCH"])
    def not_found(path: str):
        return _error(404, f"no such Solver API resource: {path!r}")

    return app
