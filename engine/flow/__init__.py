"""Flow fields: the FlowField contract, analytic fields and building them from configuration."""
