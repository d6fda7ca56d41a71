# DDS between three "hosts" made of Linux network namespaces (scripts/netns.sh), with the
# unicast configs filled from config/*-unicast-peers.xml.in. Needs root; skipped (exit 77)
# where network namespaces or veth links cannot be created. Each run has its own namespaces
# (scnp<PID>_*), so its DDS domains cannot meet those of the loopback tests either.
#   228-229  netns.dds_probe  dds_probe_peer writer in host a, reader in host b:
#                             cyclone/fastdds writer x reader, one pairing after the other

add_test(NAME netns.dds_probe
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/netns_probe_test.sh
          $<TARGET_FILE:dds_probe_peer> ${SCOLE_SOURCE_DIR})
set_tests_properties(netns.dds_probe PROPERTIES
  TIMEOUT 120
  RUN_SERIAL TRUE
  SKIP_RETURN_CODE 77)
