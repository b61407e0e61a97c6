"""Glue to RL libraries, each imported only by who uses it: Stable-Baselines3 (``sb3``),
RLlib (``rllib``) and BenchMARL (``benchmarl``, the task family and its policy adapter).
Each needs its extra (``rl``, ``rllib``, ``benchmarl``)."""
