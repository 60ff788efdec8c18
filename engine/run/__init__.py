"""The running engine: one cycle per glider (poll, record, plan, check, gate, act), the loop over all gliders, pilot requests, status, and the one-engine claims."""
