"""A user's files in, validated values out: scenario files (`scenario`: the frozen dataclasses the rest of
climb trusts), terrain profiles (`terrain_profile`), stance files of `climb region` (`stance`), the scenarios
shipped with the package (`shipped`) and the difference between two scenarios (`scenario_diff`).

Bad input ends here, with one message naming the file, the key and what is allowed (`ScenarioError`, exit 2).
May import `models` and `planner.base`; nothing else of climb.
"""
