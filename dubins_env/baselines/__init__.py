"""Baselines and scoring: the policy interface and the oracle, shortest-path and random
policies (``policies``), the turn commands and shooting correction that fly a planned path
(``control``), :func:`~dubins_env.baselines.evaluation.evaluate`, which scores
episodes the way the benchmark reports them (``evaluation``), and a predictive safety
filter that keeps the vehicles apart around any policy (``safety``)."""
