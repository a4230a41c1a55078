"""Write tests/data/golden/water_loads.npz: the water loads of the four bundled models at random states.

Generated with the hydro.py of commit 547c415 (before the terms protocol), which the terms must
reproduce. srl_tendon_fish is taken with the [water] table it had then (quadratic law, typical
coefficients, no optional term) and its fin link wetted all along (centre 0.0365 m): its bundled
file now names the selected term set and the fin plate's wetted length (issue 20).
Usage: ``python water_loads_make.py OUT.npz``.

Written again on 2026-12-25 (stop 39) when a neutrally buoyant link's net weight became
exactly 0 (:func:`symfish.derive.params.net_weight`). That rewrite left the three planar models'
loads bit for bit the same. ``paper_fish_3d``'s moved by rounding, at most 4.4e-16, through its
derivation's shared expression graph. With the rounding residue of its links' weights given back,
the code of that commit reproduced the 547c415 file exactly.
"""

import dataclasses
import sys

import numpy as np

from symfish.compile.build import build_dynamics
from symfish.model import load_model
from symfish.water.hydro import HydroOptions, build_hydro, build_hydro_terms, build_link_water

out = {}
rng = np.random.default_rng(1)
for name in ["paper_fish", "fish_4link", "srl_tendon_fish", "paper_fish_3d"]:
    m = load_model(name)
    if name == "srl_tendon_fish":  # as the file was at 547c415
        m = dataclasses.replace(
            m,
            water=dataclasses.replace(
                m.water,
                added_mass_coefficient=1.0,
                drag_coefficient=1.5,
                friction_coefficient=0.02,
                trailing_edge_scale=1.0,
                friction_law="quadratic",
                terms=(),
                extra=(),
            ),
            links=m.links[:-1] + (dataclasses.replace(m.links[-1], centre_m=(0.0365, 0.0, 0.0), wetted_length_m=None),),
            sha256=m.sha256 + ":547c415",
        )
    dyn = build_dynamics(m)
    q = rng.normal(size=dyn.n_q) * 0.3
    dq = rng.normal(size=dyn.n_q) * 0.3
    c = np.array([1.3, 2.1, 0.035, 0.8])
    for opts in [HydroOptions(), HydroOptions(gauss_points=2, eps_m_s=1e-4), HydroOptions(drag=False)]:
        tag = f"{name}-{opts.gauss_points}-{opts.drag}"
        out[tag + "-Q"] = np.array(build_hydro(m, dyn, opts)(q, dq))
        out[tag + "-Qc"] = np.array(build_hydro(m, dyn, opts, coefficients=True)(q, dq, c))
        outs = build_hydro_terms(m, dyn, opts)(q, dq)
        for k, v in zip(["te", "drag", "fric", "Fte", "P"], outs[:5], strict=True):
            out[tag + "-T" + k] = np.array(v)
        nu = rng.normal(size=(6, len(m.links))) * 0.3
        out[tag + "-W"] = np.array(build_link_water(m, opts)(nu))
        out[tag + "-Wc"] = np.array(build_link_water(m, opts, coefficients=True)(nu, c))
np.savez(sys.argv[1], **out)
