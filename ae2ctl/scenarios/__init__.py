"""What a user runs: open-loop runs, 3-2-1-1 manoeuvres, landings, the landing table, their figures."""
