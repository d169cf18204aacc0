"""Noise studies: a grid of games described in a TOML file, played by a process pool or Ray,
stored game by game in SQLite (resumable), and reported with intervals and plots.

    pursuit-mj noise-study examples/small-study.toml --out results/small --workers 2

`config` (reading the file; every name below is importable from it as well), `schema` (the
file's tables and keys), `lines` (where a key is written, for messages), `grid` (the study, its
cells and units of work), `seeds` (the games' seeds), `keywords` (the checks of the task's,
pursuers' and evaders' keyword arguments), `games` (one unit of work: a chain of learning games),
`measures` (what a game contributes), `store` (the database), `backends` (local, ray),
`report` (figures, plots, Markdown), `command` (the sub-command), `bench` (scaling).
"""
