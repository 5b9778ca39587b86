"""A local D-Wave Solver API (SAPI) service whose solvers are atmexp's offline QPU emulator.

Ocean code, atmexp's ``solver=dwave_qpu`` included, talks to it as it talks to Leap: through the
real dwave-cloud-client, over HTTP, with a token. It exists so that the QPU path can be run
offline end to end before any QPU time is spent. Every solver it offers declares itself emulated in
its properties (``emulated: true``, ``device_kind: "simulated"``), and atmexp tags runs on it
``device_kind=simulated``, never ``qpu``.

- :mod:`atmexp.sapi.codec`: the ``qp`` problem and answer encodings;
- :mod:`atmexp.sapi.solvers`: the emulated solvers and their properties;
- :mod:`atmexp.sapi.problems`: validation, queues, the emulator's answers;
- :mod:`atmexp.sapi.app`: the HTTP routes (FastAPI);
- ``python -m atmexp.sapi``: the command that serves it (:mod:`atmexp.sapi.__main__`).
"""
