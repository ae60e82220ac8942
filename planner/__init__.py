"""climb's planner: scenario files, the CasADi/Ipopt transcription of the 3-2-3 gait, plans, the CLI."""
