"""`scene`: the generic case of a scene file (fvpm.scene): the bodies' particles, run to
t_end, with the results every scene has, whatever its bodies do.

Without walls every internal force (pressure, viscous and surface-tension fluxes) acts
pairwise with opposite signs, so the total momentum must follow P(0) + M g t to round-off
and the mass must stay constant to round-off: summary.json holds both drifts and the final
momentum and centre-of-mass velocity beside these references.
"""

from pathlib import Path

import numpy as np

from fvpm.cases.common import conservation_results, run_with_output
from fvpm.scene import scene_state

NAME = "scene"
DESCRIPTION = "a scene file: fluid bodies in TOML, with conservation results"


def run(config, out_dir: Path) -> dict:
    """Run the scene of ``config`` into out_dir; returns run_with_output's dict (case,
    results, references, rows, final state and evaluation)."""
    state, domain, spacing = scene_state(config)
    g = np.asarray(config.fluid.gravity)
    p0 = state.momentum.sum(axis=0)

    def analyse(final, ev, rows, model):
        res = conservation_results(rows, external_force=g)
        mass = rows[0]["mass"]
        momentum = [rows[-1][f"momentum_{k}"] for k in "xyz"]
        res.update({"particles": len(state.radii), "momentum_final": momentum,
                    "centre_of_mass_velocity": [m / mass for m in momentum]})
        expected = p0 + mass * g * final.t
        refs = {"momentum_final": expected.tolist(),
                "centre_of_mass_velocity": (expected / mass).tolist(),
                "mass_drift_relative_max": 1e-12, "momentum_drift_normalised_max": 1e-10}
        return res, refs

    return run_with_output(config, out_dir, state, analyse, domain=domain,
                           reference_spacing=spacing)
