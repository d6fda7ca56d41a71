# Outsiders on a run's DDS domain (docs/security.md): forged inputs are refused and counted,
# and an outside reader stopped or killed mid-run does not hold the run; the digest is the
# pinned one either way. Distributed runs: run them each in a network namespace of their own
# (unshare -Urn), serially.
add_executable(scole-outsider outsider_main.cpp)
target_link_libraries(scole-outsider PRIVATE scole_lockstep scole_paths nlohmann_json::nlohmann_json)

foreach(vendor cyclone fastdds)
  foreach(attack forge stop kill)
    add_test(NAME security.${attack}.${vendor}
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/outsider_test.sh $<TARGET_FILE:scole>
              $<TARGET_FILE:scole-outsider> ${SCOLE_SOURCE_DIR}/scenarios fig6_roll30_udc10
              ${vendor} ${attack} ${SCOLE_SOURCE_DIR}/tests/pinned/digests.txt)
    set_tests_properties(security.${attack}.${vendor} PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE
      ENVIRONMENT "SCOLE_CONFIG_DIR=${SCOLE_SOURCE_DIR}/config")
  endforeach()
endforeach()

# DDS Security (--secure): the digest, an unauthenticated outsider, a member's identity used
# for a topic its permissions do not grant.
foreach(vendor cyclone fastdds)
  foreach(case digest outsider denied)
    add_test(NAME security.secure.${case}.${vendor}
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/secure_test.sh $<TARGET_FILE:scole>
              $<TARGET_FILE:scole-outsider> ${SCOLE_SOURCE_DIR}/scenarios fig6_roll30_udc10
              ${vendor} ${case} ${SCOLE_SOURCE_DIR}/tests/pinned/digests.txt)
    set_tests_properties(security.secure.${case}.${vendor} PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE
      ENVIRONMENT "SCOLE_CONFIG_DIR=${SCOLE_SOURCE_DIR}/config")
  endforeach()
endforeach()
add_test(NAME security.secure.bad_input
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/secure_bad_input.sh $<TARGET_FILE:scole>
          $<TARGET_FILE:scole-plant> ${SCOLE_SOURCE_DIR}/scenarios/fig6_roll30_udc10.toml)
set_tests_properties(security.secure.bad_input PROPERTIES TIMEOUT 60
  ENVIRONMENT "SCOLE_CONFIG_DIR=${SCOLE_SOURCE_DIR}/config")
