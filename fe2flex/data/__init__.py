"""Package data: the slew scenario of `fe2flex demo` (its CalculiX sample is
installed from sample_meshes/calculix as the package fe2flex.samples)."""
