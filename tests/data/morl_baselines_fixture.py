"""Prints the expected metric values of tests/test_evaluation.py with morl-baselines' own definitions.

Run in a venv with pymoo, after `pip download --no-deps morl-baselines` and unzipping the wheel:
    python tests/data/morl_baselines_fixture.py PATH/morl_baselines/common/performance_indicators.py
(loading the one module avoids importing torch with the rest of morl-baselines).
"""

import importlib.util
import sys

import numpy as np

spec = importlib.util.spec_from_file_location("pi", sys.argv[1])
pi = importlib.util.module_from_spec(spec)
spec.loader.exec_module(pi)
front = [np.array(p, dtype=float) for p in [[-1, 20], [-3, 100], [-5, 130], [-7, 200], [-8, 320]]]
estimate = [np.array(p, dtype=float) for p in [[-1, 20], [-4, 100], [-8, 320], [-9, 300]]]
weights = [np.array([w, 1 - w]) for w in np.linspace(0, 1, 11)]
print("hypervolume", repr(pi.hypervolume(np.array([-10.0, 0.0]), estimate)))
print("igd", repr(pi.igd(front, estimate)))
print("sparsity", repr(pi.sparsity(estimate)))
print("expected_utility", repr(pi.expected_utility(estimate, weights)))
print("cardinality", repr(pi.cardinality(estimate)))
