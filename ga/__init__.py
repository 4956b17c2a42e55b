"""mogaslam's genetic-algorithm core: a pure library (numpy, scipy, pydantic, moocore; Optuna for
strategies tpe and gp) with an ask/tell seam: no I/O, no queue, no HTTP.

from ga import MogaConfig, ParameterSpace, start, ask, tell
state = start(MogaConfig(space=ParameterSpace.preset("rtabmap"), objectives=["n_c", "n_e", "eta"]))
while not state.finished:
    state = tell(state, [my_evaluate(request) for request in ask(state)])
"""

from ga.aggregate import Aggregate
from ga.constraints import Constraint, total_violation
from ga.dominance import dominance_count, dominance_counts, dominance_rank, nondominated
from ga.engine import ask, compact, outstanding, race_progress, race_status, run_to_end, start, tell
from ga.racing import RaceStatus, Racing
from ga.ranking import NSGA2, RANKERS, DominanceCount, DominanceRank, Ranker, Ranking, SwitchingFitness, make_ranker
from ga.seeds import evaluation_seed, generation_seed, run_seed
from ga.space import GMAPPING, PRESETS, RTABMAP, Gene, ParameterSpace, Params
from ga.state import (
    Candidate,
    Evaluation,
    EvaluationPolicy,
    EvaluationRequest,
    GenerationRecord,
    MogaConfig,
    PoolMember,
    StudyState,
    race_policy,
)
from ga.summary import hypervolume
from ga.variation import make_children, mutate_one_gene, uniform_crossover

__all__ = [
    "GMAPPING",
    "NSGA2",
    "PRESETS",
    "RANKERS",
    "RTABMAP",
    "Aggregate",
    "Candidate",
    "Constraint",
    "DominanceCount",
    "DominanceRank",
    "Evaluation",
    "EvaluationPolicy",
    "EvaluationRequest",
    "Gene",
    "GenerationRecord",
    "MogaConfig",
    "ParameterSpace",
    "Params",
    "PoolMember",
    "RaceStatus",
    "Racing",
    "Ranker",
    "Ranking",
    "StudyState",
    "SwitchingFitness",
    "ask",
    "compact",
    "dominance_count",
    "dominance_counts",
    "dominance_rank",
    "evaluation_seed",
    "generation_seed",
    "hypervolume",
    "make_children",
    "make_ranker",
    "mutate_one_gene",
    "nondominated",
    "outstanding",
    "race_policy",
    "race_progress",
    "race_status",
    "run_seed",
    "run_to_end",
    "start",
    "tell",
    "total_violation",
    "uniform_crossover",
]
