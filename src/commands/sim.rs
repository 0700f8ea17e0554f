//! `rosie sim ...`: looking at the simulated world (owned by the simulator work).
