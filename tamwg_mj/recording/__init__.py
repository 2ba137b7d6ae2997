"""The rerun recording of a run: the only package that imports rerun.

``Recorder`` observes the runner through its hooks (step, trial, phase) and writes one ``.rrd``
file with a blueprint; ``tamwg view FILE.rrd`` opens it in the viewer of the same version.
"""
