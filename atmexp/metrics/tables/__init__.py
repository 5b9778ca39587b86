"""The numbers a sweep's parent-run figures draw (:mod:`atmexp.plots.aggregate`), one module per
family of figures: pure functions of the FINISHED child rows (params and metrics by name, as
:func:`atmexp.tracking.sweep.run_row` flattens them) and of the child artifacts the figure read."""
