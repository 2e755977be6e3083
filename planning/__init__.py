"""dexlift planning: the paper's catenary model, the lift paths T1/T2, joint-space planning."""
