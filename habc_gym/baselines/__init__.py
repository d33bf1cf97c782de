"""The peers of the paper's Table 9 and the anytime planners it is compared with, each a plain
``run(problem, budget, seed) -> PlanResult`` registered in :mod:`habc_gym.algorithms`.

Re-implemented from the published descriptions (not the authors' code): ``PSO-MFB``
(:mod:`~habc_gym.baselines.pso_mfb`), ``PSO-SA`` (:mod:`~habc_gym.baselines.pso_sa`), ``IAACO``
(:mod:`~habc_gym.baselines.iaaco`), ``IMOABC`` (:mod:`~habc_gym.baselines.imoabc`); ``SPSFA``
(:mod:`~habc_gym.baselines.spsfa`) is a labelled shuffled-frog-leaping stand-in. ``RRT*``
(:mod:`~habc_gym.baselines.rrt_anytime`) is the initialiser run alone as an anytime planner; the
``OMPL-*`` planners (:mod:`~habc_gym.baselines.ompl_peer`) need the optional ``ompl`` extra. The
continuous peers share one encoding and all share one bookkeeping
(:mod:`~habc_gym.baselines.encoding`).
"""
