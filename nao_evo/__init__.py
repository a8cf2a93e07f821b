"""nao_evo: the GA core (pure Python/numpy, no rclpy) and, in node modules, its ROS shell.

Core modules: genome_space (the searched box), operators (Section 3.2), algorithm (Algorithm 1),
fitness (Formula 1), controllers / trial_params / ga_params / presets (settings), try_plan (seeds),
generation_stats (Figures 3-4), run_config + run_db (persistence, resume), library (params YAML),
report (figures and the comparison table). See docs/ga.md.
"""
