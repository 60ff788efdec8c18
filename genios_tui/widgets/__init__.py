"""The panes and bars of the GENIoS screen, one widget per module."""
