"""Body waves h(x, t) of the paper's families (SPEC §4) and Lighthill quantities (SPEC §3).

Convention: x (m) from the nose (0) to the tail (L); the default wave travels
tailward, symfish phase φ = kx − 2πft (``direction="paper"`` gives the paper's
printed sin(kx + 2πft)). One CasADi definition per family serves NumPy
evaluation and symbolic use; derivatives are exact (AD). 3-D families
(:mod:`symfish.waves.spatial`: ``helical``, ``<planar family>+roll`` such as
``lh-cubic+roll``, ``nurbs3d-quadratic``/``-cubic``) have a lateral and a
vertical component; their ``h`` has a trailing axis (h_y, h_z).

Adding a wave family is one :func:`register_family` call (a row of the table in
:mod:`symfish.waves.builtin` for a built-in one, or user code; SymPy:
:func:`register_sympy_family`) that declares its parameters' roles —
``roles={"frequency": "omega", "wave_number": "kappa"}`` or ``ParamSpec(...,
role=...)`` (:mod:`symfish.waves.params`). Every verb finds the frequency and
wave number by role: gait, export, swim (``--f``, ``--wavelength``), sweep,
optimiser and report work unchanged, ``symfish families`` lists it, and a
planar family with a frequency joins the point-to-point study
(:func:`symfish.swim.options.p2p_families`; ``study=False`` keeps it out).
Re-registering a family (``replace=True``) rebuilds its cached swimmers, gait
fits and derived copies (``+roll``, ``*gain``). Its test:
``tests/waves/test_roles.py`` shows the walk.

Example::

    import casadi as ca
    from symfish.waves import make_wave, lighthill

    wave = make_wave("lh-cubic", L=0.45, k=2 * 3.14159 / 0.43, f=1.1)  # c1..c3: paper defaults
    h = wave.h([0.0, 0.2, 0.45], 0.1)              # metres, NumPy array
    d = wave.derivatives(0.45, [0.0, 0.1])          # d.h, d.h_t, d.h_x, d.h_tt, d.h_xt, d.h_xx
    x, t = ca.SX.sym("x"), ca.SX.sym("t")
    expr = wave.expr(x, t)                          # CasADi expression, numeric parameters
    F = wave.spec.function()                        # Function (x, t, p, L) -> (h, h_t, ...)
    res = lighthill(wave, U=0.15, span=0.08)        # efficiency, thrust (N), power (W)
    helix = make_wave("helical", L=0.45, k=2 * 3.14159 / 0.43, handedness=-1)  # 3-D
    h_y, h_z = helix.components(0.45, 0.1)           # lateral, vertical (m)
"""

from symfish.infra.lazy import lazy_exports

__all__ = [
    "AMPLITUDE",
    "BUILTIN_FAMILIES",
    "FREQUENCY",
    "GAIN",
    "GAIN_SUFFIX",
    "ROLE_UNITS",
    "WAVE_NUMBER",
    "family_key",
    "lookup",
    "scaled_family",
    "ROLL_SUFFIX",
    "SPATIAL_FAMILIES",
    "add_resolver",
    "nurbs_envelope_yz",
    "register_nurbs3d_family",
    "rolled_family",
    "DEFAULT_WAVE",
    "family_defaults",
    "WaveChoice",
    "wave_for",
    "wave_label",
    "DERIVATIVE_NAMES",
    "DIRECTIONS",
    "PUBLISHED_C12",
    "PUBLISHED_C3",
    "Family",
    "LighthillResult",
    "ParamSpec",
    "Wave",
    "WaveDerivatives",
    "added_mass_per_length",
    "build_lighthill_function",
    "families",
    "get_family",
    "lateral_velocity",
    "lighthill",
    "make_wave",
    "nurbs_envelope",
    "register_family",
    "register_nurbs_family",
    "register_sympy_family",
]

__getattr__, __dir__ = lazy_exports(
    __name__,
    {
        "symfish.waves.options": ("DEFAULT_WAVE", "WaveChoice"),
        "symfish.waves.defaults": ("family_defaults", "wave_for", "wave_label"),
        "symfish.waves.builtin": ("BUILTIN_FAMILIES", "PUBLISHED_C3", "PUBLISHED_C12"),
        "symfish.waves.lighthill": (
            "LighthillResult",
            "added_mass_per_length",
            "build_lighthill_function",
            "lateral_velocity",
            "lighthill",
        ),
        "symfish.waves.nurbs": (
            "nurbs_envelope",
            "nurbs_envelope_yz",
            "register_nurbs3d_family",
            "register_nurbs_family",
        ),
        "symfish.waves.registry": (
            "DERIVATIVE_NAMES",
            "DIRECTIONS",
            "Family",
            "ParamSpec",
            "add_resolver",
            "families",
            "get_family",
            "family_key",
            "lookup",
            "register_family",
        ),
        "symfish.waves.spatial": ("ROLL_SUFFIX", "SPATIAL_FAMILIES", "rolled_family"),
        "symfish.waves.params": ("AMPLITUDE", "FREQUENCY", "GAIN", "ROLE_UNITS", "WAVE_NUMBER"),
        "symfish.waves.scaled": ("GAIN_SUFFIX", "scaled_family"),
        "symfish.waves.user": ("register_sympy_family",),
        "symfish.waves.wave": ("Wave", "WaveDerivatives", "make_wave"),
    },
    first=("symfish.waves.builtin", "symfish.waves.spatial", "symfish.waves.scaled"),
)  # built-in families, resolvers
