"""A chain of games for `lockstep.play_chains` in tests: one env and one pursuer, the games'
seeds in order, each game's GameResult (or the exception that ended it) kept."""

from pursuit_mj import pursuers, suite
from pursuit_mj.game import play


class Chain:
    """task and **task_kwargs: the env's (`random` 0 unless given; team=True: two pursuers);
    pursuer, pursuer_kwargs: `pursuers.make`'s (`make_team`'s for a team)."""

    def __init__(self, task, seeds, pursuer="pure_pursuit", pursuer_kwargs=None, team=False,
                 **task_kwargs):
        task_kwargs.setdefault("random", 0)
        if team:
            task_kwargs["pursuers"] = 2
        self.env = suite.load("intercept", task, task_kwargs=task_kwargs)
        self.pursuer = (pursuers.make_team(pursuer, **(pursuer_kwargs or {})) if team else
                        pursuers.make(pursuer, **(pursuer_kwargs or {})))
        self.seeds = list(seeds)
        self.results = []

    def next_game(self):
        if not self.seeds:
            return False
        self.env.task.seed(self.seeds.pop(0))
        return True

    def finished(self, result, error):
        self.results.append(result if error is None else error)

    def play_alone(self):
        """Plays the chain's games one at a time with `run_game`; gives the chain."""
        while self.next_game():
            self.finished(play.run_game(self.env, self.pursuer), None)
        return self
