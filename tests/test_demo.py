"""The `make demo` entry point and the package's import boundaries."""

import subprocess
import sys

import numpy as np

from drake_grasp.demo import finger_chain


def test_demo_runs_and_reports_agreement():
    result = subprocess.run([sys.executable, "-m", "drake_grasp.demo"], capture_output=True,
                            text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert "CGA chain and rotation matrices agree" in result.stdout


def test_finger_chain_extended_pose():
    cga_tip, matrix_tip = finger_chain(np.zeros(3))
    np.testing.assert_allclose(cga_tip, [0.025, 0.170, 0.084], atol=1e-15)
    np.testing.assert_allclose(matrix_tip, cga_tip, atol=1e-15)


def test_cga_never_imports_pydrake():
    code = "import sys, drake_grasp.cga; print('pydrake' in sys.modules)"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            timeout=120)
    assert result.stdout.strip() == "False", result.stderr
