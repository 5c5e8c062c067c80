"""The learning benchmark: ``scoop-gym leaderboard`` runs the shipped manifest (``manifest.yml``) of tracks, rows,
hands, engines and seeds into a run folder, resumably, and writes ``results.json``, learning curves and
``leaderboard.md``.

Modules, one job each: :mod:`.manifest` (the manifest and the plan of units it resolves to), :mod:`.run`
(running a plan: lock, resume, waves, outputs), :mod:`.units` (one unit into its record), :mod:`.episodes` and
:mod:`.design` (the tracks' evaluations), :mod:`.policies` (reference policies), :mod:`.artifacts` (the
``select`` track's dataset and CNN), :mod:`.stats` (IQM, stratified bootstrap, probability of improvement, after
rliable), :mod:`.results` (``results.json``), :mod:`.curves` (learning curves and their plots) and
:mod:`.render` (``leaderboard.md`` from ``results.json``).

Needs the ``rl`` extra (stable-baselines3, torch) and, for the default engine, the ``mujoco`` extra.
"""
