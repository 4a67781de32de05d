# The forward kinematics a numpy user would write: standard DH (Eq. 1) as one 4x4 product per link over
# all configurations at once. The independent reference of the tests and the baseline of the benchmark.
import numpy as np


def numpy_tool_points(dh, tool_xyz, q_deg):
    """Standard DH (Eq. 1, A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha)) written with numpy, one row per q."""
    n = q_deg.shape[0]
    T = np.tile(np.eye(4), (n, 1, 1))
    for i, link in enumerate(dh):
        theta = np.radians(q_deg[:, i] + link["offset"])
        alpha = np.radians(link["alpha"])
        ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
        A = np.zeros((n, 4, 4))
        A[:, 0, 0], A[:, 0, 1], A[:, 0, 2], A[:, 0, 3] = ct, -st * ca, st * sa, link["a"] * ct
        A[:, 1, 0], A[:, 1, 1], A[:, 1, 2], A[:, 1, 3] = st, ct * ca, -ct * sa, link["a"] * st
        A[:, 2, 1], A[:, 2, 2], A[:, 2, 3] = sa, ca, link["d"]
        A[:, 3, 3] = 1.0
        T = T @ A
    return (T @ np.append(tool_xyz, 1.0))[:, :3]
