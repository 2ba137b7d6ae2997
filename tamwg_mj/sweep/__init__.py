"""``tamwg sweep``: many seeds of the experiment in parallel, their aggregate and figures."""
