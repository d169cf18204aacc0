"""Which of E's virtual actions a turn-rate estimate stands for, and how often that is right.

The virtual actions (rad/s) are the game's numbers, so they are always an argument here.
"""

import numpy as np


def _check_actions(virtual_actions_rad_s):
    actions = np.asarray(virtual_actions_rad_s, dtype=float)
    if actions.ndim != 1 or actions.size == 0 or not np.all(np.isfinite(actions)):
        raise ValueError("virtual_actions_rad_s must be a non-empty 1-D array of finite turn rates")
    return actions


def nearest_virtual_action(omega_rad_s, virtual_actions_rad_s):
    """Gives the index of the virtual action nearest to omega_rad_s: an int for a scalar, an int
    array of omega's shape for an array. Ties go to the lower index."""
    actions = _check_actions(virtual_actions_rad_s)
    omega = np.asarray(omega_rad_s, dtype=float)
    if not np.all(np.isfinite(omega)):
        raise ValueError("omega_rad_s must be finite")
    index = np.argmin(np.abs(omega[..., None] - actions), axis=-1)
    return int(index) if index.ndim == 0 else index


def confusion_matrix(true_indices, identified_indices, n):
    """Gives the (n, n) count matrix C with C[i, j] = how often true action i was identified as
    action j (rows: the true command, columns: the identified action)."""
    true = np.asarray(true_indices).ravel()
    found = np.asarray(identified_indices).ravel()
    if true.shape != found.shape:
        raise ValueError(f"true_indices and identified_indices differ in size: "
                         f"{true.size} vs {found.size}")
    for name, idx in (("true_indices", true), ("identified_indices", found)):
        if idx.size and (not np.issubdtype(idx.dtype, np.integer) or idx.min() < 0 or idx.max() >= n):
            raise ValueError(f"{name} must be integers in [0, {n})")
    C = np.zeros((n, n), dtype=int)
    np.add.at(C, (true.astype(int), found.astype(int)), 1)
    return C


def accuracy(true_indices, identified_indices):
    """Gives the fraction (0..1) of cycles whose identified action is the true one."""
    true, found = np.asarray(true_indices).ravel(), np.asarray(identified_indices).ravel()
    if true.shape != found.shape or true.size == 0:
        raise ValueError("true_indices and identified_indices must be non-empty and the same size")
    return float(np.mean(true == found))
