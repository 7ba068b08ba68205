# Host tests of hal/ and sim/devices: codecs, the CiA 402 master against simulated drives over
# the in-process bus, the NDI tracker client against the simulated tracker, the Linux termios
# port over a real pty, robustness (malformed frames, CRC errors, garbage, timeouts, faults,
# bus-off) and the fuzz regression corpus (tests/fuzz/corpus) replayed through the fuzz targets.
ogpoe_add_gtest_dir(hal LIBS ogpoe::hal ogpoe::sim_devices)
