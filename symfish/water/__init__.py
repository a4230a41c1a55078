"""The water: hydrodynamic terms as parts, their coefficients as named records, and their assembly.

* :mod:`symfish.water.catalogue` — each coefficient's key, physical range, source, units (plain data);
* :mod:`symfish.water.records` — a model's coefficients, by name;
* :mod:`symfish.water.terms` — the term protocol and today's terms;
* :mod:`symfish.water.hydro` — world-frame generalised forces, link-frame wrenches and diagnostics,
  all assembled from the same list of terms;
* :mod:`symfish.water.skin_friction` — the friction laws.

(Nothing is imported here: :mod:`symfish.model` reads the catalogue, and the
terms read the model.)
"""

__all__: tuple[str, ...] = ()  # a namespace of modules: it exports no names itself
