"""The run-time engine sim_node and the replay share: acceptance, clocked stepping, session."""
