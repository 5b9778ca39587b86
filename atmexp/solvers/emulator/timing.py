r"""The emulator's timing model: ``info["timing"]`` as a QPU reports it (µs).

With T_a = ``annealing_time``, or an ``anneal_schedule``'s whole duration (its last t, pauses
and a reverse anneal's way down and back up included, as a QPU reports
``qpu_anneal_time_per_sample``), T_r = readout, T_d = delay between reads (plus
``readout_thermalization``, plus ``reinitialize_time_us`` for a reverse anneal with
``reinitialize_state=True``, which sets the initial state again before every read) and T_p =
programming (plus ``programming_thermalization``), R reads cost

.. math::  t_{sampling} = R\,(T_a + T_r + T_d), \qquad t_{access} = T_p + t_{sampling}.

The defaults are the DW_2000Q_6 problem-timing data of August 2022 as shipped in
``dwave.cloud.testing.mocks.qpu_problem_timing_data("2000q")``: typical programming time
10536.81 µs, programming thermalization 1000 µs, readout 10^2.2975 ≈ 198.4 µs per read, delay
20.54 µs per read. Network and post-processing overheads are not modelled (reported as 0). The
timing model charges one programming per call, whatever ``noise_refresh``: what a caller of a QPU
pays.
"""

from __future__ import annotations

# DW_2000Q_6, August 2022 (dwave-cloud-client's recorded problem_timing_data for "2000q").
TYPICAL_PROGRAMMING_TIME_US = 10536.81
PROGRAMMING_THERMALIZATION_US = 1000.0
READOUT_TIME_US = 198.4
DELAY_TIME_US = 20.54
DEFAULT_ANNEALING_TIME_US = 20.0
ANNEALING_TIME_RANGE_US = (1.0, 2000.0)
#: DW_2000Q_6's ``max_anneal_schedule_points`` (a reverse schedule may have one more).
MAX_ANNEAL_SCHEDULE_POINTS = 12


def timing_model(
    *,
    num_reads: int,
    annealing_time_us: float,
    readout_time_us: float,
    delay_us: float,
    programming_time_us: float,
) -> dict[str, float]:
    """``info["timing"]`` of a QPU call, in µs (module docstring).

    >>> t = timing_model(num_reads=10, annealing_time_us=20, readout_time_us=100, delay_us=20,
    ...                  programming_time_us=1000)
    >>> t["qpu_sampling_time"], t["qpu_access_time"]
    (1400.0, 2400.0)
    """
    sampling = num_reads * (annealing_time_us + readout_time_us + delay_us)
    return {
        "qpu_anneal_time_per_sample": float(annealing_time_us),
        "qpu_readout_time_per_sample": float(readout_time_us),
        "qpu_delay_time_per_sample": float(delay_us),
        "qpu_programming_time": float(programming_time_us),
        "qpu_sampling_time": float(sampling),
        "qpu_access_time": float(programming_time_us + sampling),
        "qpu_access_overhead_time": 0.0,
        "total_post_processing_time": 0.0,
        "post_processing_overhead_time": 0.0,
    }
