"""A study's report: per cell the win rate with its Wilson 95 % interval, the identification
accuracy, the filter's RMSE and NEES; plots against the noise level; a Markdown summary.

Files written to the study's directory (each to a temporary name, then renamed):
`report.md`, `summary.json` (the same figures, for programs), `win_rate.png`,
`identification.png`, `filter.png`.

How each figure is made, from the games' rows (store.GAME_COLUMNS):
- win rate: P's wins over the games that finished (a timeout is not a win; failed games are
  left out and listed), interval scipy's Wilson score interval at 95 %;
- P's wins by kind (`outcomes.wins_by_kind`): its interceptions (capture, ball out, ball
  stopped) and E's fouls (evader_foul), and the interception rate over the same games with its
  Wilson interval;
- identification accuracy (`measures`: after the first second, against the virtual action
  nearest E's true mean turn rate over the cycle the measurement shows): the mean over games of
  each game's fraction of correctly identified cycles, interval mean ± t(0.975, n-1) · s /
  sqrt(n) over the games (the cycles of one game are far from independent, so an interval over
  cycles would be much too narrow); the same mean in the cycles without P-E contact, and,
  beside both, against E's command;
- RMSE: pooled over every cycle of the cell's games: position (m, Euclidean), heading (rad),
  speed (m/s), turn rate (rad/s); one game whose track runs away can dominate it, so the
  median over games of each game's position RMSE is given beside it;
- NEES: mean over the cycles (a consistent filter gives 5, the state's dimension) and the
  fraction of cycles inside the one-run 95 % chi-square band (0.95 when consistent).
The plots pool the cells of a line (filter, pursuer, horizon) over the start angles, and place
the noise levels evenly along x.
"""

import json
import math

import numpy as np
from scipy import stats

from pursuit_mj.experiments.study import measures, outcomes, provenance
from pursuit_mj.game import scenario

FILES = ("report.md", "summary.json", "win_rate.png", "identification.png", "filter.png")
_LEVEL_ROUND = 12


def wilson(k, n, confidence=0.95):
    """(low, high): the Wilson score interval of k successes in n trials (NaN for n = 0)."""
    if n == 0:
        return math.nan, math.nan
    interval = stats.binomtest(int(k), int(n)).proportion_ci(confidence, method="wilson")
    return float(interval.low), float(interval.high)


def mean_interval(values, confidence=0.95, low=0.0, high=1.0):
    """(mean, low, high) of values with a Student-t interval (NaN where n < 2), clipped to
    [low, high] (the range a fraction can take)."""
    values = np.asarray(values, dtype=float)
    if values.size == 0:
        return math.nan, math.nan, math.nan
    mean = float(values.mean())
    if values.size < 2:
        return mean, math.nan, math.nan
    half = float(stats.t.ppf(0.5 + confidence / 2, values.size - 1)
                 * values.std(ddof=1) / math.sqrt(values.size))
    return mean, max(low, mean - half), min(high, mean + half)


def wins_by_kind_figures(names):
    """P's wins among the outcome `names` of finished games by kind (`outcomes.wins_by_kind`):
    {"interceptions", "interception_rate", "interception_low", "interception_high" (its Wilson
    95 % interval), "evader_fouls"}; the rate NaN where no game finished."""
    names = list(names)
    caught, fouled = outcomes.wins_by_kind(names)
    low, high = wilson(caught, len(names))
    return {"interceptions": caught,
            "interception_rate": caught / len(names) if names else math.nan,
            "interception_low": low, "interception_high": high, "evader_fouls": fouled}


def _sum(rows, key):
    values = [r[key] for r in rows if r[key] is not None]
    return (sum(values), len(values)) if values else (None, 0)


def _game_fractions(rows, part, whole):
    """Each game's part / whole, over the games where both are known and whole > 0."""
    return [r[part] / r[whole] for r in rows
            if r.get(part) is not None and r.get(whole)]


def aggregate(rows):
    """The figures of a group of game rows (one cell, or a line's point): a dict."""
    ok = [r for r in rows if r["status"] == "ok"]
    wins = sum(r["pursuer_won"] for r in ok)
    low, high = wilson(wins, len(ok))
    tally = {}
    for r in ok:
        tally[r["outcome"]] = tally.get(r["outcome"], 0) + 1
    accuracies = _game_fractions(ok, "ident_correct", "ident_cycles")
    accuracy, acc_low, acc_high = mean_interval(accuracies)
    figures = {"games": len(rows), "ok": len(ok), "failed": len(rows) - len(ok), "wins": wins,
               "win_rate": wins / len(ok) if ok else math.nan, "win_low": low,
               "win_high": high, **wins_by_kind_figures(r["outcome"] for r in ok),
               "outcomes": dict(sorted(tally.items())),
               "ident_games": len(accuracies), "ident_accuracy": accuracy,
               "ident_low": acc_low, "ident_high": acc_high}
    for name, part, whole in (("ident_command_accuracy", "ident_command_correct", "ident_cycles"),
                              ("ident_free_accuracy", "ident_free_correct", "ident_free_cycles"),
                              ("ident_free_command_accuracy", "ident_free_command_correct",
                               "ident_free_cycles")):
        figures[name] = mean_interval(_game_fractions(ok, part, whole))[0]
    cycles, _ = _sum(ok, "est_cycles")
    for name, key in (("rmse_xy_m", "sq_err_xy"), ("rmse_theta_rad", "sq_err_theta"),
                      ("rmse_v_mps", "sq_err_v"), ("rmse_omega_rad_s", "sq_err_omega")):
        total, _ = _sum(ok, key)
        figures[name] = math.sqrt(total / cycles) if total is not None and cycles else math.nan
    per_game = [math.sqrt(r["sq_err_xy"] / r["est_cycles"]) for r in ok
                if r["sq_err_xy"] is not None and r["est_cycles"]]
    figures["rmse_xy_median_game_m"] = float(np.median(per_game)) if per_game else math.nan
    nees_cycles, _ = _sum(ok, "nees_cycles")
    nees_sum, _ = _sum(ok, "nees_sum")
    inside, _ = _sum(ok, "nees_inside")
    figures["nees_mean"] = nees_sum / nees_cycles if nees_cycles else math.nan
    figures["nees_in_band"] = inside / nees_cycles if nees_cycles else math.nan
    return figures


def _line_key(row):
    return (row["filter"], row["pursuer"], row["horizon"], row["evader"])


def _line_label(key, horizons, evaders=()):
    name, pursuer, horizon, evader = key
    return f"{name} / {pursuer}" + (f" (k={horizon})" if horizon is not None and
                                    len(horizons) > 1 else "") + (
        f" vs {evader}" if len(evaders) > 1 else "")


def summarise(study, rows):
    """{"cells": [...], "lines": {...}, "failed": [...], "missing_keys": [...]} from the rows."""
    by_cell = {}
    for r in rows:
        by_cell.setdefault(r["cell_id"], []).append(r)
    cells = []
    for cell in study.cells():
        group = by_cell.get(cell.cell_id, [])
        cells.append({"cell_id": cell.cell_id, "noise_level": cell.noise_level,
                      "filter": cell.filter, "pursuer": cell.pursuer, "horizon": cell.horizon,
                      "evader": cell.evader,
                      "start_angle_rad": cell.start_angle_rad, **aggregate(group)})
    lines = {}
    present = {_line_key(r) for r in rows}
    keys = [k for k in dict.fromkeys((c.filter, c.pursuer, c.horizon, c.evader)
                                     for c in study.cells())
            if k in present]                      # in the grid's order
    for key in keys:
        points = []
        for level in study.levels:
            group = [r for r in rows if _line_key(r) == key and
                     round(r["noise_level"], _LEVEL_ROUND) == round(level, _LEVEL_ROUND)]
            if group:
                points.append({"noise_level": level, **aggregate(group)})
        lines[_line_label(key, study.horizons, study.evaders)] = points
    failed = [{k: r[k] for k in ("cell_id", "chain", "game", "seed", "filter", "pursuer",
                                 "evader", "noise_level", "error")}
              for r in rows if r["status"] != "ok"]
    missing = sorted({k for r in rows if r["missing_keys"] for k in r["missing_keys"].split(",")})
    return {"cells": cells, "lines": lines, "failed": failed, "missing_keys": missing}


def _level_label(study):
    units = {"sigma_xy": "m", "sigma_theta": "rad", "p": "", "n_cycles": "cycles",
             "jump_xy": "m", "jump_theta": "rad"}
    names = [f"{s}.{p}" + (f" ({units[p]})" if units[p] else "") for s, p in study.vary]
    return "noise level: " + ", ".join(names)


def _plot_lines(ax, lines, levels, value, low=None, high=None, scale=1.0):
    """One line per entry of `lines` against the noise levels, placed evenly (the levels are
    the tick labels) and dodged sideways a little so that equal values stay apart."""
    position = {round(level, _LEVEL_ROUND): i for i, level in enumerate(levels)}
    count = max(len(lines), 1)
    for index, (label, points) in enumerate(lines.items()):
        dodge = 0.12 * (index - (count - 1) / 2) / max(count - 1, 1)
        x = np.array([position[round(p["noise_level"], _LEVEL_ROUND)] for p in points]) + dodge
        y = np.array([p[value] for p in points], dtype=float) * scale
        line, = ax.plot(x, y, "o-", label=label, ms=4)
        if low is not None:
            lo = np.array([p[low] for p in points], dtype=float) * scale
            hi = np.array([p[high] for p in points], dtype=float) * scale
            ax.errorbar(x, y, yerr=[np.nan_to_num(y - lo), np.nan_to_num(hi - y)], fmt="none",
                        ecolor=line.get_color(), capsize=3, lw=0.9)
    ax.set_xticks(range(len(levels)), [f"{level:g}" for level in levels])


def plot(study, summary, out):
    """Writes win_rate.png, identification.png and filter.png to out."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from pursuit_mj import atomic

    lines, xlabel, levels = summary["lines"], _level_label(study), study.levels
    figures = (("win_rate.png", "win_rate", "win_low", "win_high", "P's win rate (%)",
                "P's win rate, Wilson 95 % interval"),
               ("identification.png", "ident_accuracy", "ident_low", "ident_high",
                "identification accuracy (%)", "E's action identified, 95 % interval"))
    for name, value, low, high, ylabel, title in figures:
        fig, ax = plt.subplots(figsize=(7.5, 4.5))
        _plot_lines(ax, lines, levels, value, low, high, scale=100.0)
        ax.set_ylim(-2, 102)
        ax.set(xlabel=xlabel, ylabel=ylabel, title=f"{study.name}: {title}")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        atomic.save(out / name, lambda f: fig.savefig(f, format="png", dpi=110))
        plt.close(fig)
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.5))
    _plot_lines(left, lines, levels, "rmse_xy_m")
    left.set(ylabel="position RMSE (m)", title="Filter error")
    _plot_lines(right, lines, levels, "nees_mean")
    right.axhline(measures.STATE_DIM, color="k", lw=0.8, ls="--", label="consistent (5)")
    right.set_yscale("log")
    right.set(ylabel="mean NEES", title="Filter consistency")
    for ax in (left, right):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.supxlabel(xlabel, fontsize=10)
    fig.tight_layout()
    atomic.save(out / "filter.png", lambda f: fig.savefig(f, format="png", dpi=110))
    plt.close(fig)


def _pct(value, low=None, high=None):
    if value is None or math.isnan(value):
        return "-"
    text = f"{100 * value:.1f} %"
    if low is not None and not math.isnan(low):
        text += f" [{100 * low:.1f}, {100 * high:.1f}]"
    return text


def _num(value, digits=3):
    return "-" if value is None or math.isnan(value) else f"{value:.{digits}g}"


# A sequence longer than this is written by its length: an evader's parameters, say.
_LONGEST_WRITTEN = 8


def kwargs_text(items):
    """'legal = True, step_s = 0.5': keyword arguments ((name, value), ...) as text, a long
    sequence as '(322 values)'."""
    def value_text(value):
        if isinstance(value, (tuple, list)) and len(value) > _LONGEST_WRITTEN:
            return f"({len(value)} values)"
        return repr(value)
    return ", ".join(f"{name} = {value_text(value)}" for name, value in items)


def per_name_text(table, what):
    """A study's keyword arguments per name, ((name or "" for every one, ((key, value), ...)),
    ...), as text: 'legal = True' where they are every `what`'s alone, else 'every pursuer:
    legal = True; self_adaptive: c0 = 2.0'."""
    if all(name == "" for name, _ in table):
        return "; ".join(kwargs_text(items) for _, items in table)
    return "; ".join(f"{name or f'every {what}'}: {kwargs_text(items)}" for name, items in table)


def markdown(study, summary, runs, code=None, libraries=None):
    """The report's Markdown text; code: the digest of the code that played the games;
    libraries: {library: version} of the libraries and Python that played them."""
    d = study.describe()
    starts = "random starts" if study.task == scenario.RANDOM_TASK else (
        "start angles " + ", ".join(f"{a:g}" for a in study.start_angles) + " rad")
    lines = [f"# Noise study: {study.name}", ""]
    several = len(study.evaders) > 1        # an evader column only where the grid varies E
    if study.description:
        lines += [study.description.strip(), ""]
    noise = "; ".join(f"{s} " + ", ".join(f"{k} = {v:g}" for k, v in p.items())
                      for s, p in d["noise"]["stages"]) or "exact"
    lines += [f"- task `{study.task}`, {starts}; {study.chains_per_cell} chain(s) of "
              f"{study.games_per_chain} learning games per cell; study seed {study.seed}",
              (f"- noise: {noise}; varied: {', '.join(d['noise']['vary'])} over "
               f"{', '.join(f'{v:g}' for v in study.levels)}; the filter assumes the "
               f"{study.filter_assumes} noise" if study.vary else
               f"- noise: {noise}; no noise grid (one level)"),
              f"- filters {', '.join(study.filters)}; pursuers {', '.join(study.pursuers)}; "
              f"horizons {', '.join(map(str, study.horizons))}; evaders "
              f"{', '.join(study.evaders)}",
              f"- {sum(c['games'] for c in summary['cells'])} games stored of "
              f"{study.total_games}; {len(summary['failed'])} failed"]
    if code:
        lines.append(f"- games played by code `{code}` (`pursuit_mj.experiments.study."
                     "provenance`: the game's sources, the models and the library versions)")
    if libraries:
        lines.append(f"- libraries: {provenance.libraries_text(libraries)}")
    if study.task_kwargs:
        lines.append(f"- the task's keyword arguments: {kwargs_text(study.task_kwargs)}")
    for what, table in (("pursuer", study.pursuer_kwargs), ("evader", study.evader_kwargs)):
        if table:
            lines.append(f"- the {what}s' keyword arguments: {per_name_text(table, what)}")
    for run in runs:
        if run["finished_unix"] and run["games"]:
            seconds = run["finished_unix"] - run["started_unix"]
            lines.append(f"- run {run['run_id']}: {run['games']} games in {seconds:.0f} s on "
                         f"`{run['backend']}` with {run['workers']} worker(s) "
                         f"({run['games'] / seconds:.2f} games/s)")
    lines += ["", "![win rate](win_rate.png)", "", "![identification](identification.png)", "",
              "![filter](filter.png)", "", "## Cells", "",
              "Win rate: P's wins over finished games, Wilson 95 % interval; P's wins split "
              f"into its {outcomes.KINDS_TEXT}, the interception rate with its Wilson 95 % "
              "interval. Identification: "
              "mean over games of the fraction of cycles after the first second whose observed "
              "virtual action is the one nearest E's true mean turn rate over the cycle the "
              "measurement shows, 95 % t interval; no contact: the same in the cycles without "
              "P-E contact in that cycle or the one before; E's command: the same cycles "
              "judged against E's command instead. RMSE pooled over "
              "cycles (median game: the median of the games' own position RMSE); NEES: mean "
              f"over cycles (consistent: {measures.STATE_DIM}) and fraction inside the 95 % "
              "band.", "",
              "| noise level | filter | pursuer | " + ("evader | " if several else "")
              + "k | start (rad) | games | wins | interceptions | E's fouls | win rate "
              "[95 %] | interception rate [95 %] | outcomes | identification [95 %] | "
              "no contact | E's command | "
              "command, no contact | RMSE pos (m) | "
              "median game | RMSE θ (rad) | RMSE v (m/s) | RMSE ω (rad/s) | NEES | in band |",
              "|" + "---|" * (23 + several)]
    for c in summary["cells"]:
        counts = " ".join(f"{c['outcomes'][o]}{outcomes.letter(o)}"
                          for o in outcomes.order(c["outcomes"]))
        start = "random" if c["start_angle_rad"] is None else f"{c['start_angle_rad']:g}"
        games = f"{c['ok']} (+{c['failed']} failed)" if c["failed"] else f"{c['ok']}"
        level = f"{c['noise_level']:g}" if study.vary else "-"      # "-": no noise grid
        lines.append(
            f"| {level} | {c['filter']} | {c['pursuer']} | "
            + (f"{c['evader']} | " if several else "") +
            f"{'-' if c['horizon'] is None else c['horizon']} | {start} | {games} | "
            f"{c['wins']} | {c['interceptions']} | {c['evader_fouls']} | "
            f"{_pct(c['win_rate'], c['win_low'], c['win_high'])} | "
            f"{_pct(c['interception_rate'], c['interception_low'], c['interception_high'])} | "
            f"{counts} | "
            f"{_pct(c['ident_accuracy'], c['ident_low'], c['ident_high'])} | "
            f"{_pct(c['ident_free_accuracy'])} | {_pct(c['ident_command_accuracy'])} | "
            f"{_pct(c['ident_free_command_accuracy'])} | "
            f"{_num(c['rmse_xy_m'])} | {_num(c['rmse_xy_median_game_m'])} | "
            f"{_num(c['rmse_theta_rad'])} | {_num(c['rmse_v_mps'])} | "
            f"{_num(c['rmse_omega_rad_s'])} | {_num(c['nees_mean'])} | "
            f"{_pct(c['nees_in_band'])} |")
    lines += ["", f"Outcomes: {outcomes.legend()}.", ""]
    if summary["failed"]:
        lines += ["## Failed games", "", "| cell | chain | game | seed | error |",
                  "|---|---|---|---|---|"]
        lines += [f"| {f['cell_id']} | {f['chain']} | {f['game']} | {f['seed']} | "
                  f"{(f['error'] or '').replace('|', '/')} |" for f in summary["failed"]]
        lines.append("")
    if summary["missing_keys"]:
        lines += ["## Not measured", "", "The games' trajectories lack "
                  + ", ".join(f"`{k}`" for k in summary["missing_keys"])
                  + ": the measures that need them are left blank.", ""]
    return "\n".join(lines)


def _json_safe(value):
    if isinstance(value, float) and math.isnan(value):
        return None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_json_safe(v) for v in value]
    return value


def write(study, store, out):
    """Writes the report's files to out; gives the summary dict."""
    from pursuit_mj import atomic

    summary = summarise(study, store.rows())
    plot(study, summary, out)
    code = store.code_digest()
    libraries = store.libraries()
    atomic.write_text(out / "report.md", markdown(study, summary, store.runs(), code, libraries))
    atomic.write_text(out / "summary.json", json.dumps(
        _json_safe({"study": study.describe(), "code_digest": code, "libraries": libraries,
                    **summary}), indent=1)
        + "\n")
    return summary
