"""The `pursuit-mj` command: table1, render, noise-study, train-evader, league and bench.

Every sub-command has --help, which shows each option's default and choices, and sensible
defaults. A bad argument or input gives a one-line error (a study file: one line per mistake)
and exit status 2, never a traceback (set PURSUIT_MJ_DEBUG=1 to see one). Everything is checked
before anything is simulated. The sub-commands share one vocabulary: --workers (default: one
per core), --no-progress, --out, --force.
"""

import argparse
import functools
import os
import sys
import time


class _Formatter(argparse.ArgumentDefaultsHelpFormatter):
    """--help with each option's default (where it has one worth showing) and choices."""

    def _get_help_string(self, action):
        text = action.help or ""
        default = action.default
        if (default is None or default is argparse.SUPPRESS or action.nargs == 0
                or "default" in text or text is argparse.SUPPRESS):
            return text          # a flag, or a help that says its default itself
        if isinstance(default, (tuple, list)):
            default = ",".join(f"{v:g}" if isinstance(v, float) else str(v) for v in default)
        return f"{text} (default: {default})".replace("%", "%%").strip()


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", _Formatter)
        super().__init__(*args, **kwargs)

    def add_argument(self, *args, **kwargs):
        if "help" not in kwargs and kwargs.get("default") is not None and args[0] != "-h":
            kwargs["help"] = "(default: %(default)s)"     # every option shows its default
        return super().add_argument(*args, **kwargs)

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


class UsageError(Exception):
    """Bad input from the command line: printed as one line, exit status 2."""


def _number_list(convert, what, example):
    """An argparse type: comma-separated numbers, converted, with a one-line error."""
    def parse(text):
        try:
            values = tuple(convert(part) for part in text.split(",") if part.strip())
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"{what} must be comma-separated numbers, e.g. {example}; got {text!r}") from None
        if not values:
            raise argparse.ArgumentTypeError(f"no {what} in {text!r}")
        return values
    return parse


_angle_numbers = _number_list(float, "angles", "0,1.0,1.25 (rad)")


def _angles(text):
    angles = _angle_numbers(text)
    twice = sorted({f"{a:g}" for a in angles if angles.count(a) > 1})
    if twice:
        raise argparse.ArgumentTypeError(f"angle(s) {', '.join(twice)} given twice in {text!r}; "
                                         "each start angle is one chain of games")
    return angles


def _game_numbers(text):
    numbers = _number_list(int, "games", "1,25,50")(text)
    if min(numbers) < 1:
        raise argparse.ArgumentTypeError(f"game numbers start at 1, got {text!r}")
    return numbers


def _names(text):
    names = tuple(part.strip() for part in text.split(",") if part.strip())
    if not names:
        raise argparse.ArgumentTypeError(f"no names in {text!r}")
    return names


def _int(text):
    """int(text), or a one-line argparse error."""
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None


def positive_int(text):
    """An argparse type: a whole number > 0, with a one-line error."""
    value = _int(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {value}")
    return value


# render's start angle where --angle is not given (the dribble and shot tasks).
_RENDER_ANGLE_RAD = 1.0
# render's pursuer where neither --pursuer nor --team is given.
_RENDER_PURSUER = "self_adaptive"


def _render(args):
    from pursuit_mj import evaders, pursuers, suite
    from pursuit_mj.experiments import protocol, render, table1

    # Everything the encoder would refuse, and every flag, is checked before the game is played.
    fmt = render.video_format(args.out, args.format)
    render.check_out_folder(args.out)
    fps = args.fps or (25 if fmt == "gif" else 30)
    drawn = args.task == "random"
    if drawn and args.angle is not None:
        raise UsageError("--angle is E's start angle of --task dribble and shot; --task random "
                         "draws E's and P's starts from --seed")
    angle = _RENDER_ANGLE_RAD if args.angle is None else args.angle
    warnings = render.check_video(fmt, args.width, args.height, fps)
    for warning in warnings + ([] if drawn else table1.angle_warnings([angle])):
        print(f"pursuit-mj render: warning: {warning}", file=sys.stderr)
    if args.team is not None:
        for flag, given in (("--pursuer", args.pursuer), ("--horizon", args.horizon)):
            if given is not None:
                raise UsageError(f"{flag} is the 1-v-1 game's; --team {args.team} names the "
                                 f"team's two pursuers (P0, P1) and their settings itself: "
                                 f"give --team or {flag}, not both")
    args.pursuer = args.pursuer or _RENDER_PURSUER
    args.horizon = args.horizon or protocol.HORIZON
    predictive = args.pursuer in pursuers.PREDICTIVE
    if args.legal and not predictive and args.team is None:
        raise UsageError(f"--legal is a form of the predictive pursuers "
                         f"({', '.join(pursuers.PREDICTIVE)}), not of {args.pursuer!r}")
    if args.evader_weights is not None and args.evader != "learned":
        raise UsageError(f"--evader-weights FILE is the learned evader's: give it with --evader "
                         f"learned, not --evader {args.evader}")
    try:
        evader = evaders.make(args.evader, **(
            {} if args.evader_weights is None else {"weights": args.evader_weights}))
    except ValueError as error:      # a weights file missing or not of the learned form
        raise UsageError(f"--evader-weights: {error}" if args.evader_weights else
                         str(error)) from None
    task_kwargs = {"random": args.seed, "evader": evader}
    if not drawn:
        task_kwargs["start_angle"] = angle
    if args.contact is not None:
        task_kwargs["contact"] = args.contact
    if args.team is not None:
        task_kwargs["pursuers"] = 2
    env = suite.load("intercept", args.task, task_kwargs=task_kwargs)
    from pursuit_mj.experiments.study import games
    # The caption's start heading is read from the game after its reset (the random task's too).
    if args.team is not None:
        pursuer = pursuers.make_team(args.team, legal=True)
        caption = render.Caption.of_team(args.team, args.evader, args.task,
                                         weights=args.evader_weights, contact=args.contact)
    else:
        pursuer = games.make_pursuer(args.pursuer, env=env, horizon=args.horizon,
                                     **({"legal": True} if args.legal else {}))
        caption = render.Caption.of_game(args.pursuer, args.evader, args.task, legal=args.legal,
                                         horizon=args.horizon, weights=args.evader_weights,
                                         contact=args.contact)
    recorder = render.FrameRecorder(env.physics, args.camera, args.width, args.height, fps,
                                    caption=caption)
    started = time.perf_counter()
    outcome = render.record_game(env, pursuer, recorder, progress=args.progress)
    path = render.write_video(recorder.frames, args.out, fps, fmt)
    poses = dict(recorder.start_poses)
    ex, ey, eh = poses.pop("evader")
    starts = ", ".join(f"{render.robot_label(name)} at ({x:.2f}, {y:.2f}) m heading {h:.2f} rad"
                       for name, (x, y, h) in poses.items())
    team = f" of the {args.team} team" if args.team is not None else ""
    game = (f"random game{team} (drawn from --seed {args.seed}: E at ({ex:.2f}, {ey:.2f}) m "
            f"heading {eh:.2f} rad, {starts})" if drawn else
            f"{args.task} game{team} at start angle {eh:.2f} rad")
    rules = f" (contact {args.contact})" if args.contact else ""
    result = (render.outcome_text(outcome, render.deciding_pursuer(env.task.referee, outcome),
                                  team=True) if team else render.outcome_text(outcome))
    print(f"{game}{rules}: {result} after {env.physics.time():.1f} s; "
          f"{len(recorder.frames)} frames -> {path} ({time.perf_counter() - started:.1f} s)")


def _workers_help():
    from pursuit_mj.experiments.study.command import default_workers

    return (f"worker processes (local) or CPUs of a local Ray cluster; the results do not "
            f"depend on it (default: one per core, {default_workers()} here)")


def _lockstep_help():
    from pursuit_mj.experiments.study.backends import LOCKSTEP_ROWS

    return (f"games a worker plays in lockstep, their physics, filters and plans in shared "
            f"batch calls (default {LOCKSTEP_ROWS}; 1: one at a time); the results do not "
            f"depend on it")


def _table1(args):
    from pursuit_mj.experiments import protocol, table1

    if args.noise is None:
        sigma_xy, sigma_theta = table1.Table1Config.sigma_xy_m, table1.Table1Config.sigma_theta_rad
    else:
        sigma_xy, sigma_theta = args.noise
    if args.team:
        return _team_table1(args, sigma_xy, sigma_theta)
    args.out = args.out or "results/table1"
    config = table1.Table1Config(angles=args.angles, games=args.games, pursuers=args.pursuers,
                                 horizon=args.horizon, sigma_xy_m=sigma_xy,
                                 sigma_theta_rad=sigma_theta, seed=args.seed,
                                 task_kwargs={"contact": args.contact} if args.contact else (),
                                 pursuer_kwargs=dict(protocol.LEGAL_KWARGS) if args.legal
                                 else (),
                                 evader=args.evader)
    config.study(args.plot_games)               # checks the plot games before anything runs
    _play_table1(args, config, functools.partial(table1.play, config, args.out,
                                                 plot_games=args.plot_games),
                 f"{', '.join(table1.FILES)}, paths/, preferences/")


def _team_table1(args, sigma_xy, sigma_theta):
    from pursuit_mj.experiments import protocol, team_table1

    # The team Table 1 plays every team and the solo legal pursuer: these choose nothing there.
    for flag, given in (("--pursuers", args.pursuers != protocol.PAIRED),
                        ("--horizon", args.horizon != protocol.HORIZON), ("--legal", args.legal),
                        ("--plot-games", args.plot_games is not None)):
        if given:
            raise UsageError(f"{flag} is the solo Table 1's; --team plays the teams "
                             f"{', '.join(team_table1.TEAMS)} and the solo legal "
                             f"{team_table1.SOLO} pursuer at k = {protocol.HORIZON}")
    args.out = args.out or "results/table1-team"
    config = team_table1.TeamTable1Config(
        angles=args.angles, games=args.games, sigma_xy_m=sigma_xy, sigma_theta_rad=sigma_theta,
        seed=args.seed, task_kwargs={"contact": args.contact} if args.contact else (),
        evader=args.evader)
    _play_table1(args, config, functools.partial(team_table1.play, config, args.out),
                 ", ".join(team_table1.FILES))


def _play_table1(args, config, play, files):
    """Warns of `config`'s warnings, plays it (`play(**the run options)`), prints the study runner's
    notes and the report, then what was played now and stored, and the `files` written."""
    for text in config.warnings():
        print(f"pursuit-mj table1: warning: {text}", file=sys.stderr)
    result = play(workers=args.workers, force=args.force, progress=args.progress,
                  backend=args.backend, address=args.address, lockstep_rows=args.lockstep)
    for note in result.notes:
        print(f"table1: {note}", file=sys.stderr)
    print(open(f"{args.out}/table1.md").read())
    print(f"table1: {_played_now(result.played, result.wall_s)}, {result.stored} of "
          f"{config.study().total_games} stored ({args.backend}); results in {args.out}/ "
          f"({files})")


def _played_now(played, wall_s):
    """'N games played now in T s (R games/s)': what a run played, not what its folder holds."""
    speed = f" ({played / wall_s:.1f} games/s)" if played and wall_s > 0 else ""
    return f"{played} games played now in {wall_s:.1f} s{speed}"


def _bench(args):
    from pursuit_mj.experiments import bench

    only = None
    if args.only:
        try:
            only = bench.measurements_for(args.only)
        except ValueError as error:
            raise UsageError(str(error)) from None
    results = bench.run(quick=args.quick, only=only, progress=args.progress and not args.json)
    print(bench.to_json(results) if args.json else bench.table(results))


def _run_arguments(parser, force_help=None):
    """The options every sub-command that plays many games shares (--force where force_help
    says what it does)."""
    from pursuit_mj.experiments.study.command import BACKENDS

    parser.add_argument("--workers", type=positive_int, default=None, metavar="N",
                        help=_workers_help())
    parser.add_argument("--backend", choices=BACKENDS, default="local",
                        help="local: a process pool; ray: a Ray cluster (pip install .[cluster])")
    parser.add_argument("--address", default=None, metavar="HOST:PORT",
                        help="Ray cluster to join (default: $RAY_ADDRESS, else a local one)")
    parser.add_argument("--lockstep", type=positive_int, default=None, metavar="N",
                        help=_lockstep_help())
    if force_help is not None:
        parser.add_argument("--force", action="store_true", help=force_help)
    _progress_argument(parser)


def _progress_argument(parser):
    parser.add_argument("--no-progress", dest="progress", action="store_false",
                        help="no progress bar")


def _noise_study_arguments(parser):
    parser.add_argument("study", metavar="STUDY.toml", help="the study file (see examples/)")
    parser.add_argument("--out", required=True, metavar="DIR",
                        help="the study's directory: database, report, exports")
    parser.add_argument("--export", default=None, metavar="csv[,parquet]",
                        help="also write DIR/games.csv and/or DIR/games.parquet (needs pyarrow)")
    _run_arguments(parser, "run even if DIR holds another study's database (it is moved "
                               "aside)")
    return parser


def _noise_study(args):
    from pursuit_mj.experiments.study import command

    return command.main(args.study, args.out, workers=args.workers, backend=args.backend,
                        force=args.force, export=args.export, address=args.address,
                        progress=args.progress, lockstep_rows=args.lockstep)


def _train_evader(args):
    from pursuit_mj.experiments import training

    config = training.TrainingConfig(
        against=args.against, legal=args.legal, games_per_candidate=args.games_per_candidate,
        generations=args.generations, population=args.population, sigma0=args.sigma0,
        seed=args.seed, validation_games=args.validation_games, label=args.label)
    result = training.train(config, args.out, workers=args.workers, backend=args.backend,
                            address=args.address, progress=args.progress, force=args.force,
                            lockstep_rows=args.lockstep)
    for note in result.notes:
        print(f"train-evader: {note}", file=sys.stderr)
    last = result.history[-1] if result.history else {}
    print(f"train-evader: {_played_now(result.played, result.wall_s)}, "
          f"{result.generations} of {config.generations} generations "
          f"({result.generations * config.games_per_generation} of {config.total_games} games) "
          f"stored; last generation: mean E win rate "
          f"{last.get('mean_fitness', float('nan')):.3f}, validation "
          f"{last.get('validation', float('nan')):.3f}; weights {args.out}/{training.WEIGHTS}, "
          f"curve {args.out}/{training.CURVE}")


def _whole_number(low, what, high=None):
    """An argparse type: a whole number >= low (and <= high), the error naming what is
    allowed."""
    def parse(text):
        value = _int(text)
        if value < low or (high is not None and value > high):
            bound = f">= {low}" if high is None else f"from {low} to {high}"
            raise argparse.ArgumentTypeError(f"{what} must be a whole number {bound}, got "
                                             f"{value}")
        return value
    return parse


def _positive_float(text):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (value > 0 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"expected a finite number > 0, got {text!r}")
    return value


def _train_evader_arguments(commands):
    from pursuit_mj.experiments import training

    defaults = training.TrainingConfig()
    parser = commands.add_parser(
        "train-evader", help="train the learned evader by CMA-ES (resumable)",
        description="Train the learned evader (an MLP residual on the rule-based evader) by "
        "CMA-ES: each candidate plays a chain of `random` games against the pursuer; its "
        "fitness is E's win rate. A checkpoint every generation in DIR (a stopped run resumes "
        "there), the weights DIR/learned.npz, DIR/history.csv and DIR/learning_curve.png.")
    parser.add_argument("--against", default=defaults.against, choices=[
        n for n in _pursuer_names() if n != "oracle"], metavar="NAME",
        help="the pursuer E trains against, one of: " + ", ".join(
            n for n in _pursuer_names() if n != "oracle"))
    parser.add_argument("--legal", action=argparse.BooleanOptionalAction, default=defaults.legal,
                        help="the pursuer's legal form (the default; --no-legal: the paper's)")
    parser.add_argument("--games-per-candidate", type=_whole_number(1, "--games-per-candidate"),
                        default=defaults.games_per_candidate, metavar="N",
                        help="games a candidate plays a generation (all on the same seeds)")
    parser.add_argument("--generations", type=_whole_number(1, "--generations"),
                        default=defaults.generations, metavar="G",
                        help="CMA-ES generations in all (a resumed run plays the rest)")
    parser.add_argument("--population", type=_whole_number(2, "--population"),
                        default=defaults.population, metavar="P",
                        help="candidates a generation")
    parser.add_argument("--sigma0", type=_positive_float, default=defaults.sigma0,
                        help="CMA-ES's initial step size (the parameters start at zero: the "
                             "rule-based evader)")
    parser.add_argument("--validation-games", type=_whole_number(0, "--validation-games"),
                        default=defaults.validation_games, metavar="N",
                        help="fixed validation games the CMA mean plays each generation (0: "
                             "none)")
    parser.add_argument("--seed", type=_whole_number(0, "--seed"), default=defaults.seed,
                        help="the seed every game's seed and CMA-ES's draws come from")
    parser.add_argument("--label", default="",
                        help="what this run is, written into the weights' configuration")
    parser.add_argument("--out", default="results/evader", metavar="DIR",
                        help="the run's directory: checkpoint, weights, history, curve")
    _run_arguments(parser, "run even if DIR holds another training's checkpoint (it and the "
                           "files beside it are moved aside)")
    parser.set_defaults(run=_train_evader)


# The league's options of the solo pursuers' form, which the team league refuses.
_LEAGUE_SOLO_FORM = (("--legal/--no-legal", "legal"), ("--legal-prediction", "legal_prediction"),
                     ("--evader-speed", "evader_speed"), ("--horizon", "horizon"))


def _noting(action):
    """`action` that also notes its dest in the namespace's `given` (an option given, even at
    its default)."""

    class Noting(action):
        def __call__(self, parser, namespace, values, option_string=None):
            super().__call__(parser, namespace, values, option_string)
            namespace.given = getattr(namespace, "given", frozenset()) | {self.dest}

    return Noting


def _league(args):
    from pursuit_mj import pursuers
    from pursuit_mj.experiments import league, protocol

    for flag, name in _LEAGUE_SOLO_FORM:
        if args.team and name in getattr(args, "given", ()):
            raise UsageError(f"{flag} is the solo league's; --team plays the teams "
                             f"({', '.join(pursuers.TEAM_NAMES)}) in their own legal form at "
                             f"k = {protocol.HORIZON}: give --team or {flag}, not both")
    config = league.LeagueConfig(
        pursuers=args.pursuers, evaders=args.evaders, games=args.games, angles=args.angles,
        random_chains=args.random_chains, legal=args.legal,
        legal_prediction=args.legal_prediction, evader_speed=args.evader_speed,
        contact=args.contact, seed=args.seed, horizon=args.horizon,
        evader_weights=args.evader_weights, team=args.team)
    result = league.run(config, args.out, workers=args.workers, backend=args.backend,
                        address=args.address, force=args.force, progress=args.progress,
                        lockstep_rows=args.lockstep)
    for note in result.notes:
        print(f"league: {note}", file=sys.stderr)
    print(open(f"{args.out}/league.md").read())
    print(f"league: {_played_now(result.played, result.wall_s)}, "
          f"{result.stored} of {config.total_games} stored; results in {args.out}/ "
          f"({', '.join(league.FILES)}, "
          f"{', '.join(f'{starts}/study.sqlite' for starts in league.STARTS)})")
    if result.failed:
        print(f"league: {result.failed} game(s) failed (listed in {args.out}/league.md)",
              file=sys.stderr)
        return 1
    return 0


def _league_arguments(commands):
    from pursuit_mj import evaders, pursuers
    from pursuit_mj.experiments import league, protocol
    from pursuit_mj.game import referee, scenario

    defaults = league.LeagueConfig.__dataclass_fields__
    parser = commands.add_parser(
        "league", help="every pursuer against every evader, with intervals (resumable)",
        description="Play a league: every pursuer against every evader, in chains of learning "
        "games on Table 1's starts and on held-out random starts, stored game by game in "
        "DIR/table1_starts/ and DIR/held_out/ (a stopped run resumes where it was); then write "
        "DIR/league.md (P's win rates with Wilson intervals, and self_adaptive - "
        "equal_preference paired on the same seeds with a paired t interval over chains), "
        "DIR/win_rates.png and DIR/summary.json. --team: the teams of two pursuers against "
        "the evaders, in the team task.")
    parser.add_argument("--team", action="store_true",
                        help="a team league: teams of two pursuers (pursuers.make_team) against "
                             "the evaders in the team task, in their own legal form (not with "
                             "--legal, --legal-prediction, --evader-speed, --horizon)")
    parser.add_argument("--pursuers", type=_names, default=None,
                        help="comma-separated pursuer names, from: " + ", ".join(_pursuer_names())
                        + "; with --team team names, from: " + ", ".join(pursuers.TEAM_NAMES)
                        + " (default: " + ",".join(protocol.PAIRED) + "; with --team all "
                        "teams)")
    parser.add_argument("--evaders", type=_names, default=defaults["evaders"].default,
                        help="comma-separated evader names, from: "
                        + ", ".join(evaders.PLAYABLE_BY_NAME))
    parser.add_argument("--evader-weights", default=None, metavar="FILE",
                        help=f"the {league.LEARNED} evader's weights, an .npz that train-evader "
                             f"writes (DIR/learned.npz); --evaders must name {league.LEARNED} "
                             "(default: the shipped weights)")
    parser.add_argument("--games", type=positive_int, default=defaults["games"].default,
                        metavar="N", help="games in a chain (one pursuer and evader object)")
    parser.add_argument("--angles", type=_angles, default=defaults["angles"].default,
                        help="Table 1's start angles in rad, one chain each")
    parser.add_argument("--random-chains", type=_whole_number(0, "--random-chains"),
                        default=defaults["random_chains"].default, metavar="C",
                        help="chains on held-out random starts per pursuer x evader (0: none)")
    parser.add_argument("--legal", action=_noting(argparse.BooleanOptionalAction),
                        default=defaults["legal"].default,
                        help="the predictive pursuers' legal form (the default; --no-legal: the "
                             "paper's)")
    parser.add_argument("--legal-prediction", choices=scenario.LEGAL_PREDICTIONS,
                        action=_noting(argparse._StoreAction),
                        default=defaults["legal_prediction"].default,
                        help="what the legal form predicts of the bodies: the brake rule, or "
                             "each action held for the step (docs/scenario.md, The legal "
                             "pursuer)")
    parser.add_argument("--evader-speed", choices=scenario.LEGAL_EVADER_SPEEDS, default=None,
                        action=_noting(argparse._StoreAction),
                        help="the speed the legal form predicts E at: the one P's filter "
                             "estimates, or E's top speed (default: the legal form's, "
                             "estimated)")
    parser.add_argument("--contact", choices=referee.CONTACT_RULES, default=None,
                        help="the body-contact rule (default: the task's, foul)")
    parser.add_argument("--horizon", type=_horizon, default=defaults["horizon"].default,
                        action=_noting(argparse._StoreAction), help=_horizon_help())
    parser.add_argument("--seed", type=_whole_number(0, "--seed"), default=0,
                        help="the seed every game's seed comes from (0: Table 1's own games on "
                             "its starts)")
    parser.add_argument("--out", default="results/league", metavar="DIR",
                        help="the league's directory: databases and report")
    _run_arguments(parser, "run even if DIR holds another league's databases (they are moved "
                           "aside)")
    parser.set_defaults(run=_league)


def _noise_pair(text):
    try:
        values = tuple(float(part) for part in text.split(","))
    except ValueError:
        values = ()
    if len(values) != 2 or min(values) < 0:
        raise argparse.ArgumentTypeError(
            f"noise must be SIGMA_XY,SIGMA_THETA (m, rad, >= 0; 0,0 for exact), got {text!r}")
    return values


def _horizon(text):
    from pursuit_mj.experiments import protocol

    value = positive_int(text)
    if value not in protocol.HORIZONS:
        raise argparse.ArgumentTypeError(f"the horizon k is {protocol.HORIZONS[0]} to "
                                         f"{protocol.HORIZONS[-1]}, got {value}")
    return value


def _horizon_help():
    from pursuit_mj.experiments import protocol

    return f"prediction steps k ({protocol.HORIZONS[0]}-{protocol.HORIZONS[-1]})"


def _pursuer_names():
    from pursuit_mj import pursuers

    return pursuers.NAMES


def _build():
    parser = _Parser(prog="pursuit-mj", description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    from pursuit_mj import evaders
    from pursuit_mj.experiments import protocol
    from pursuit_mj.game import referee, scenario

    table1 = commands.add_parser("table1", help="the paper's Table 1 protocol, beside its rows",
                                 description="Play the paper's Table 1 protocol (every start "
                                 "angle x pursuer: a chain of learning games), stored chain by "
                                 "chain in OUT/study.sqlite (a stopped run resumes where it was),"
                                 " then write OUT/table1.md, games.csv, plots and preferences.")
    table1.add_argument("--games", type=positive_int, default=scenario.TABLE1_GAMES,
                        help="games in a row per start angle")
    table1.add_argument("--angles", type=_angles, default=scenario.TABLE1_START_ANGLES_RAD,
                        help="comma-separated start angles in rad, each once")
    table1.add_argument("--pursuers", type=_names, default=protocol.PAIRED,
                        help="comma-separated pursuer names, from: " + ", ".join(_pursuer_names()))
    table1.add_argument("--horizon", type=_horizon, default=protocol.HORIZON, help=_horizon_help())
    table1.add_argument("--noise", type=_noise_pair, default=None,
                        help="observation noise SIGMA_XY,SIGMA_THETA in m, rad (default: "
                             f"{scenario.OBSERVATION_SIGMA_XY_M:g},"
                             f"{scenario.OBSERVATION_SIGMA_THETA_RAD:g}; 0,0 for exact views)")
    table1.add_argument("--contact", choices=referee.CONTACT_RULES, default=None,
                        help="the body-contact rule (docs/scenario.md, Body contact; default: "
                             "the task's, foul)")
    table1.add_argument("--evader", choices=evaders.PLAYABLE_BY_NAME, default=protocol.EVADER,
                        help="E (default: the rule-based evader, the paper's)")
    table1.add_argument("--legal", action="store_true",
                        help="the predictive pursuers' legal form (speeds x turn rates and the "
                             "brake rule; docs/scenario.md, The legal pursuer); default: the "
                             "paper's form")
    table1.add_argument("--seed", type=_whole_number(0, "--seed", 2**63 - 1), default=0,
                        help="the seed every game's seed comes from")
    table1.add_argument("--team", action="store_true",
                        help="the team intercept: every team (pursuers.make_team) and the solo "
                             "legal self_adaptive pursuer on the same seeds, two pursuers "
                             "against E")
    table1.add_argument("--out", default=None, metavar="DIR",
                        help="the results' directory: database, table, CSV, plots (default: "
                             "results/table1; with --team results/table1-team)")
    table1.add_argument("--plot-games", type=_game_numbers, default=None,
                        help="comma-separated game numbers whose paths are drawn in OUT/paths/ "
                             "(default: the first and the last)")
    _run_arguments(table1, "replace results of another configuration in --out (its "
                               "database is moved aside; its plots and preferences removed)")
    table1.add_argument("--quiet", dest="progress", action="store_false",
                        help=argparse.SUPPRESS)       # the old name of --no-progress
    table1.set_defaults(run=_table1)

    study = commands.add_parser("noise-study", help="an estimation-noise study from a TOML file: "
                                "resumable, on every core or a Ray cluster")
    _noise_study_arguments(study)
    study.set_defaults(run=_noise_study)

    _train_evader_arguments(commands)
    _league_arguments(commands)

    bench = commands.add_parser(
        "bench", help="the benchmarks: speed against the physics limit",
        description="Measure what makes studies cheap, each figure a median of repeated "
        "timings: the physics' real-time factor (bare mj_step, the limit) and the closed "
        "loop's share of it, an environment step against bare physics, P's decision time for "
        "each horizon k (the paper's form and the legal one), the filter's update, headless "
        "frames a second, a short Table 1 and a study's scaling over workers; printed as a "
        "table with each figure beside its target (or as one JSON object).")
    bench.add_argument("--json", action="store_true", help="one JSON object on stdout")
    bench.add_argument("--quick", action="store_true",
                       help="a smoke test of every measurement (CI), not the figures: no targets "
                            "are checked")
    bench.add_argument("--only", type=_names, default=None,
                       help="comma-separated figures to measure, by their --json keys (e.g. "
                            "physics_rtf,decision_ms) or measurement names (default: all)")
    _progress_argument(bench)
    bench.set_defaults(run=_bench)

    from pursuit_mj.experiments import render as render_module

    cameras = render_module.cameras()
    render = commands.add_parser(
        "render", help="render one game to MP4 or GIF, headless",
        description="Play one game and write it to a video (MP4 or GIF), headless: from the "
        "play camera (straight down, following every robot and the ball) or one of the "
        "scene's, with a caption naming the players, E's start heading as played, the time and "
        "the outcome, and a ring round the ball; --team plays two pursuers (P0, P1) against E "
        "and names each in its colour and who decided the game. Everything is checked before "
        "the game is played; the video's folder must exist.")
    render.add_argument("--task", default=scenario.TABLE1_TASK, choices=scenario.TASKS,
                        help="the game's start: E dribbling at --angle, E's shot along it, or "
                             "starts drawn from --seed")
    render.add_argument("--angle", type=float, default=None,
                        help=f"E's start angle of the dribble and shot tasks, rad (default: "
                             f"{_RENDER_ANGLE_RAD}; the random task draws it)")
    render.add_argument("--pursuer", default=None, choices=_pursuer_names(),
                        metavar="NAME", help="one of: " + ", ".join(_pursuer_names())
                        + f" (default: {_RENDER_PURSUER}; not with --team)")
    from pursuit_mj import pursuers

    render.add_argument("--team", default=None, choices=pursuers.TEAM_NAMES, metavar="NAME",
                        help="a team game instead: two pursuers (P0, P1) against E, one of: "
                             + ", ".join(pursuers.TEAM_NAMES)
                             + " (default: none, the 1-v-1 game; not with --pursuer or "
                             "--horizon)")
    render.add_argument("--evader", choices=evaders.PLAYABLE_BY_NAME, default="rule_based",
                        metavar="NAME", help="E, one of: " + ", ".join(evaders.PLAYABLE_BY_NAME)
                        + " (default: the rule-based evader, the paper's)")
    render.add_argument("--evader-weights", default=None, metavar="FILE",
                        help="the learned evader's weights (the learned.npz that train-evader "
                             "writes; only with --evader learned; default: the shipped ones)")
    render.add_argument("--contact", choices=referee.CONTACT_RULES, default=None,
                        metavar="RULE", help="the body-contact rule, one of: "
                        + ", ".join(referee.CONTACT_RULES) + " (docs/scenario.md, Body contact;"
                        " default: the task's, foul)")
    render.add_argument("--horizon", type=_horizon, default=None,
                        help=_horizon_help() + f" (default: {protocol.HORIZON}; not with --team)")
    render.add_argument("--legal", action="store_true",
                        help="a predictive pursuer's legal form (default: the paper's form; a "
                             "team plays its own form)")
    render.add_argument("--camera", default=render_module.PLAY_CAMERA, choices=cameras,
                        help=f"{render_module.PLAY_CAMERA}: straight down, following P, E "
                             "(a team's pursuers too) and the ball; the scene's own: overview, "
                             "the whole field from above; broadcast, from the side")
    render.add_argument("--width", type=positive_int, default=640, help="pixels")
    render.add_argument("--height", type=positive_int, default=480, help="pixels")
    render.add_argument("--fps", type=positive_int, default=None,
                        help="frames per second of game time (default: 30 for MP4, 25 for GIF; "
                             "a GIF takes at most 50)")
    render.add_argument("--format", choices=("mp4", "gif"), default=None,
                        help="default: from the --out suffix (.mp4 or .gif)")
    render.add_argument("--seed", type=_whole_number(0, "--seed", 2**32 - 1), default=0,
                        help="the game's seed (numpy's range: 0 to 2**32 - 1)")
    render.add_argument("--out", default="results/game.mp4", metavar="FILE",
                        help="the video file (.mp4 or .gif), in a folder that exists")
    _progress_argument(render)
    render.set_defaults(run=_render)
    return parser


# Options whose values may start with "-" (a negative number list, e.g. --noise -0.1,0.02),
# which argparse would otherwise take for an option and answer "expected one argument".
_SIGNED_VALUES = ("--noise",)


def _joined_signed_values(argv):
    """argv with `--noise -0.1,0.02` written as `--noise=-0.1,0.02`, so that the value's own
    check (not argparse's option parsing) says what is wrong with it."""
    out, args = [], list(argv)
    while args:
        arg = args.pop(0)
        if arg in _SIGNED_VALUES and args and args[0].startswith("-") and len(args[0]) > 1 \
                and (args[0][1].isdigit() or args[0][1] == "."):
            arg = f"{arg}={args.pop(0)}"
        out.append(arg)
    return out


def main(argv=None):
    parser = _build()
    args = parser.parse_args(_joined_signed_values(sys.argv[1:] if argv is None else argv))
    try:
        status = args.run(args)
    except KeyboardInterrupt:
        print(f"{parser.prog} {args.command}: interrupted", file=sys.stderr)
        return 130
    except (UsageError, ValueError, TypeError, OSError, RuntimeError) as error:
        if os.environ.get("PURSUIT_MJ_DEBUG"):
            raise
        lines = getattr(error, "errors", None) or (
            [str(error).splitlines()[0]] if str(error) else [type(error).__name__])
        for message in lines:
            print(f"{parser.prog} {args.command}: error: {message}", file=sys.stderr)
        return 2
    return status or 0


if __name__ == "__main__":
    sys.exit(main())
