"""The decision-time benchmark (tools/bench): its statistics (not its timings: those are machine-dependent) and
its option errors."""

import numpy as np
import pytest

from tools.bench.mpc import _worst_decision


def test_worst_decision_is_the_largest_median_not_the_largest_spike():
    # 3 passes over a 4-decision episode: decision 2 is slow in every pass (60-70 us), decision 1
    # has one 500 us spike (jitter) but a median of 10 us
    cpu = np.array(
        [
            [5.0, 500.0, 60.0, 8.0],
            [6.0, 10.0, 70.0, 9.0],
            [5.0, 11.0, 65.0, 7.0],
        ]
    ).ravel()
    nodes = np.tile([10, 20, 2500, 30], 3)
    res = _worst_decision(cpu, nodes, n_decisions=4)
    assert res == {
        "long_cpu_worst_decision": 2,
        "long_cpu_worst_decision_median_us": 65.0,
        "long_cpu_worst_decision_nodes": 2500,
        "long_repeats_per_decision": 3,
    }


def test_worst_decision_with_a_partial_last_pass():
    # 6 calls on a 4-decision episode: decisions 0 and 1 timed twice, 2 and 3 once
    cpu = np.array([1.0, 2.0, 3.0, 40.0, 100.0, 2.0])
    res = _worst_decision(cpu, np.arange(6), n_decisions=4)
    assert res["long_cpu_worst_decision"] == 0  # median of (1, 100) = 50.5 > 40
    assert res["long_cpu_worst_decision_median_us"] == 50.5
    assert res["long_repeats_per_decision"] == 2


def test_bench_mpc_param_errors_name_the_parameter():
    from tools.bench.__main__ import main as bench_main

    with pytest.raises(SystemExit, match=r"'mpc-brute.horizon=8': only mpc-long's parameters can be set"):
        bench_main(["mpc", "--param", "mpc-brute.horizon=8"])
    with pytest.raises(SystemExit, match=r"--param: .*unexpected keyword argument 'horizn'"):
        bench_main(["mpc", "--param", "mpc-long.horizn=8"])
    with pytest.raises(SystemExit, match=r"--param: horizon must be an integer in \[1, 20\], got 0"):
        bench_main(["mpc", "--param", "mpc-long.horizon=0"])
