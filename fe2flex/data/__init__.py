"""Package data: the inputs of `fe2flex demo` (a copy of
sample_meshes/calculix/bus_hub_clamped.{frd,inp,dat}, whose README says how they were made by
CalculiX 2.20, and the demo's slew scenario), so the demo runs from a pip install."""
