"""Missions flown on gsim's simulated gliders by the real engine: on a virtual clock (seconds for days) or live on the wall clock."""
