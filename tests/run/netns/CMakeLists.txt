# DDS between three "hosts" made of Linux network namespaces (scripts/netns.sh), with the
# unicast configs filled from config/*-unicast-peers.xml.in. Needs root; skipped (exit 77)
# where network namespaces or veth links cannot be created. Each run has its own namespaces
# (scnp<PID>_*, scnr<PID>_*), so its DDS domains cannot meet those of the loopback tests.
#   228-229  netns.dds_probe  dds_probe_peer writer in host a, reader in host b:
#                             cyclone/fastdds writer x reader, one pairing after the other
#   228-229  netns.three_host_run  scole run in host c; plant, sensors, maneuver, actuators in
#                             host a and the controllers in host b through [[launch]]
#                             templates; fig6 and fig6 per node, Cyclone and mixed; each
#                             digest equal to the in-process run's
# Both are RUN_SERIAL: they share the domains.
# netns_kill_to_exit.sh (not a test: a measurement for docs/security.md) times kill -9 of a
# component in another host to the run's exit, launched or joined; run it by hand, as root.

add_test(NAME netns.dds_probe
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/netns_probe_test.sh
          $<TARGET_FILE:dds_probe_peer> ${SCOLE_SOURCE_DIR})
set_tests_properties(netns.dds_probe PROPERTIES
  TIMEOUT 120
  RUN_SERIAL TRUE
  SKIP_RETURN_CODE 77)

add_test(NAME netns.three_host_run
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/netns_run_test.sh
          $<TARGET_FILE:scole> ${SCOLE_SOURCE_DIR})
set_tests_properties(netns.three_host_run PROPERTIES
  TIMEOUT 180
  RUN_SERIAL TRUE
  SKIP_RETURN_CODE 77)
