# The safety net: every shipped scenario gives its pinned digest (digests.txt) in process, over
# Cyclone DDS, over Fast DDS and mixed. A scenario added to scenarios/ without a pinned digest
# fails here. The distributed runs pick their own domain (scole run: 100..149, a lock file
# each), so two of them may run side by side (ctest -j 2): a lockstep run waits on its hops
# more than it computes.
file(GLOB scole_pinned_scenarios CONFIGURE_DEPENDS ${SCOLE_SOURCE_DIR}/scenarios/*.toml)
foreach(f IN LISTS scole_pinned_scenarios)
  get_filename_component(name ${f} NAME_WE)
  foreach(transport inprocess cyclone fastdds mixed)
    add_test(NAME pinned.${transport}.${name}
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_digest.sh $<TARGET_FILE:scole>
              ${SCOLE_SOURCE_DIR}/scenarios ${name} ${transport}
              ${CMAKE_CURRENT_SOURCE_DIR}/digests.txt)
    set_tests_properties(pinned.${transport}.${name} PROPERTIES TIMEOUT 120
      ENVIRONMENT "SCOLE_CONFIG_DIR=${SCOLE_SOURCE_DIR}/config")
  endforeach()
endforeach()
