"""The judgements before anything reaches a glider: is the input plausible, is the forecast trusted, is the plan safe, and the gate that decides."""
