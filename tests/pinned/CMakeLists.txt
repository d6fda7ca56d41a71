# The safety net: every shipped scenario gives its pinned digest (digests.txt) in process, over
# Cyclone DDS, over Fast DDS and mixed. A scenario added to scenarios/ without a pinned digest
# fails here. The distributed runs pick their own domain (scole run: 100..149, a lock file
# each) and run serially: five or more processes each on 2 cores.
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
    if(NOT transport STREQUAL "inprocess")
      set_tests_properties(pinned.${transport}.${name} PROPERTIES RUN_SERIAL TRUE)
    endif()
  endforeach()
endforeach()
