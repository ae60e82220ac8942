"""climb's views: matplotlib figures and rerun recordings, drawn from `models` results and plans."""
