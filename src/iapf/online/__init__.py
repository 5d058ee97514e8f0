"""Online navigation (SPEC §7): drive a simulated robot closed loop."""
