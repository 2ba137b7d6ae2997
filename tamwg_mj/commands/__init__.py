"""Sub-commands of the tamwg CLI, one module each."""
