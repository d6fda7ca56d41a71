# Outsiders on a run's DDS domain (docs/security.md): forged inputs are refused and counted,
# and an outside reader stopped or killed mid-run does not hold the run; the digest is the
# pinned one either way. Each run takes a free DDS domain of its own (scole run's default), so
# two may run at once; the early attack's fixed domain (85) is locked. By hand, run them in a
# network namespace of their own (unshare -Urn).
add_executable(scole-outsider outsider_main.cpp)
target_link_libraries(scole-outsider PRIVATE scole_lockstep scole_paths nlohmann_json::nlohmann_json)

foreach(vendor cyclone fastdds)
  foreach(attack forge stop kill early)
    add_test(NAME security.${attack}.${vendor}
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/outsider_test.sh $<TARGET_FILE:scole>
              $<TARGET_FILE:scole-outsider> ${SCOLE_SOURCE_DIR}/scenarios fig6_roll30_udc10
              ${vendor} ${attack} ${SCOLE_SOURCE_DIR}/tests/run/pinned/digests.txt)
    set_tests_properties(security.${attack}.${vendor} PROPERTIES TIMEOUT 180
      ENVIRONMENT "SCOLE_CONFIG_DIR=${SCOLE_SOURCE_DIR}/config")
  endforeach()
endforeach()
set_tests_properties(security.early.cyclone security.early.fastdds PROPERTIES
  RESOURCE_LOCK scole_dds_domain_85)

# Liveliness leases, forking [[launch]] wrappers, the orchestrator killed, stale registry
# entries (liveliness_test.sh). Each on a DDS domain of its own (81..99: 241..250 are past the
# RTPS port mapping, which ends at 232); run them in a network namespace of their own too
# (unshare -Urn). Fast DDS 2.9 readers do not see an AUTOMATIC writer of one participant lose
# its lease while another participant's AUTOMATIC writers are alive (eProsima/Fast-DDS#4373,
# fixed in later releases): a Fast DDS reader sees a member or the orchestrator lost when its
# participant is dropped at its participant lease, which is the writers' (dds::make_participant).
set(_live_cases
  "stop.plant cyclone 81 stop plant"
  "stop.controller cyclone 82 stop controller"
  "stop.actuators mixed 83 stop actuators"
  "joined cyclone 84 joined"
  "wrapper cyclone 87 wrapper"
  "wrapper fastdds 86 wrapper"
  "orphans cyclone 88 orphans"
  "stale cyclone 89 stale"
  "stop.plant fastdds 91 stop plant"
  "stop.controller fastdds 92 stop controller"
  "stop.actuators fastdds 93 stop actuators"
  "joined fastdds 94 joined"
  "orphans fastdds 95 orphans"
  "orphans mixed 96 orphans")
foreach(c IN LISTS _live_cases)
  string(REPLACE " " ";" c "${c}")
  list(GET c 0 name)
  list(GET c 1 vendor)
  list(GET c 2 domain)
  list(SUBLIST c 3 -1 rest)
  add_test(NAME security.live.${name}.${vendor}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/liveliness_test.sh $<TARGET_FILE:scole>
            ${SCOLE_SOURCE_DIR}/scenarios ${vendor} ${domain}
            ${SCOLE_SOURCE_DIR}/tests/run/pinned/digests.txt ${rest})
  set_tests_properties(security.live.${name}.${vendor} PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE
    ENVIRONMENT "SCOLE_CONFIG_DIR=${SCOLE_SOURCE_DIR}/config")
endforeach()

# DDS Security (--secure): the digest, an unauthenticated outsider, a member's identity used
# for a topic its permissions do not grant.
foreach(vendor cyclone fastdds)
  foreach(case digest outsider denied)
    add_test(NAME security.secure.${case}.${vendor}
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/secure_test.sh $<TARGET_FILE:scole>
              $<TARGET_FILE:scole-outsider> ${SCOLE_SOURCE_DIR}/scenarios fig6_roll30_udc10
              ${vendor} ${case} ${SCOLE_SOURCE_DIR}/tests/run/pinned/digests.txt)
    set_tests_properties(security.secure.${case}.${vendor} PROPERTIES TIMEOUT 180
      ENVIRONMENT "SCOLE_CONFIG_DIR=${SCOLE_SOURCE_DIR}/config")
  endforeach()
endforeach()
add_test(NAME security.secure.bad_input
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/secure_bad_input.sh $<TARGET_FILE:scole>
          $<TARGET_FILE:scole-plant> ${SCOLE_SOURCE_DIR}/scenarios/fig6_roll30_udc10.toml)
set_tests_properties(security.secure.bad_input PROPERTIES TIMEOUT 60
  ENVIRONMENT "SCOLE_CONFIG_DIR=${SCOLE_SOURCE_DIR}/config")

# Swap requests and replies from an outsider built from the IDL and Cyclone DDS's C API alone
# (swap_forger.c): the owner's swap done, the forgeries dropped and counted, the digest the
# clean run's. DDS domain 40, in a network namespace of its own.
add_executable(scole-swap-forger swap_forger.c)
target_link_libraries(scole-swap-forger PRIVATE scole_idl_cyclone)
add_test(NAME security.swap_forgery.cyclone
  COMMAND unshare -Urn bash ${CMAKE_CURRENT_SOURCE_DIR}/swap_forgery_test.sh $<TARGET_FILE:scole>
          $<TARGET_FILE:scole-swap-forger> ${SCOLE_SOURCE_DIR}/scenarios/swap_roll30_natural_to_udc.toml 40)
set_tests_properties(security.swap_forgery.cyclone PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE
  ENVIRONMENT "SCOLE_CONFIG_DIR=${SCOLE_SOURCE_DIR}/config")

# The run's files attacked by another local user (shared_files_test.sh): domain locks, the run
# registry and its entries, the output folder, the same run id twice. As root, in a mount and a
# network namespace of its own (tmpfs /tmp and /run), the other user being nobody; skipped
# (77) when not root or when the namespaces cannot be made. DDS domains: its own network
# namespace's (47 is named by a planted entry, never joined).
add_test(NAME security.files
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/shared_files_test.sh $<TARGET_FILE:scole>
          $<TARGET_FILE:scole-plant> ${SCOLE_SOURCE_DIR}/scenarios)
set_tests_properties(security.files PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE SKIP_RETURN_CODE 77
  ENVIRONMENT "SCOLE_CONFIG_DIR=${SCOLE_SOURCE_DIR}/config")

# Grants and membership attacked by an outsider built from the IDL and Cyclone DDS's C API
# alone (grant_forger.c): forged and replayed grants, copied Status (a member's place claimed
# with what it sent), a grant flood from before the run; against a run over Cyclone DDS and one
# over Fast DDS (the forger is Cyclone's: the vendors interoperate). The digest must be the
# clean run's, exit 0, the refusals counted against the outsider. Each in a network namespace
# of its own.
add_executable(scole-grant-forger grant_forger.c)
target_link_libraries(scole-grant-forger PRIVATE scole_idl_cyclone)
foreach(vendor cyclone fastdds)
  foreach(mode grants status early)
    add_test(NAME security.grant_forgery.${mode}.${vendor}
      COMMAND unshare -Urn bash ${CMAKE_CURRENT_SOURCE_DIR}/grant_forgery_test.sh $<TARGET_FILE:scole>
              $<TARGET_FILE:scole-grant-forger> ${SCOLE_SOURCE_DIR}/scenarios/fig6_roll30_udc10.toml
              46 ${mode} ${vendor})
    set_tests_properties(security.grant_forgery.${mode}.${vendor} PROPERTIES TIMEOUT 180
      ENVIRONMENT "SCOLE_CONFIG_DIR=${SCOLE_SOURCE_DIR}/config")
  endforeach()
endforeach()

# DDS Security between the two vendors (mixed_handshake_test.cpp): a Cyclone and a Fast DDS
# participant with a run's material authenticate and deliver samples, either way, signed and
# encrypted. DDS domain 44, in a network namespace of its own.
add_executable(security_mixed_handshake_test mixed_handshake_test.cpp)
target_link_libraries(security_mixed_handshake_test PRIVATE scole_security scole_dds
                      GTest::gtest_main)
add_test(NAME security.secure.mixed_handshake
  COMMAND unshare -Urn sh -c "ip link set lo up && exec \"$0\""
          $<TARGET_FILE:security_mixed_handshake_test>)
set_tests_properties(security.secure.mixed_handshake PROPERTIES TIMEOUT 180
  ENVIRONMENT "SCOLE_CONFIG_DIR=${SCOLE_SOURCE_DIR}/config")

# A secured run over both vendors (secure_mixed_test.sh): its digest is the same secured run's
# over Cyclone alone, signed and encrypted. DDS domain 45, in a network namespace of its own.
foreach(mode sign encrypt)
  add_test(NAME security.secure.mixed.${mode}
    COMMAND unshare -Urn bash ${CMAKE_CURRENT_SOURCE_DIR}/secure_mixed_test.sh $<TARGET_FILE:scole>
            ${SCOLE_SOURCE_DIR}/scenarios/fig6_roll30_udc10.toml 45 ${mode})
  set_tests_properties(security.secure.mixed.${mode} PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE
    ENVIRONMENT "SCOLE_CONFIG_DIR=${SCOLE_SOURCE_DIR}/config")
endforeach()

# Floods of every topic of a run from an outsider built from the IDL and Cyclone DDS's C API
# alone (flooder.c, 10000 samples/s for 10 s): the digest the clean run's, every process's
# peak memory within 1.5 x its clean peak. DDS domain 42, in a network namespace of its own.
add_executable(scole-flooder flooder.c)
target_link_libraries(scole-flooder PRIVATE scole_idl_cyclone)
add_test(NAME security.floods.cyclone
  COMMAND unshare -Urn bash ${CMAKE_CURRENT_SOURCE_DIR}/floods_test.sh $<TARGET_FILE:scole>
          $<TARGET_FILE:scole-flooder>
          ${SCOLE_SOURCE_DIR}/scenarios/swap_roll30_natural_then_udc_scheduled.toml 42)
set_tests_properties(security.floods.cyclone PROPERTIES TIMEOUT 240 RUN_SERIAL TRUE
  ENVIRONMENT "SCOLE_CONFIG_DIR=${SCOLE_SOURCE_DIR}/config")

# Every DDS participant index of a domain held by another process (its ports bound; any local
# user can): the run picks another domain, and --domain of that one is refused naming it. In a
# network namespace of its own.
add_test(NAME security.participant_indices
  COMMAND unshare -Urn bash ${CMAKE_CURRENT_SOURCE_DIR}/participant_index_test.sh $<TARGET_FILE:scole>
          ${SCOLE_SOURCE_DIR}/scenarios/fig6_roll30_udc10.toml)
set_tests_properties(security.participant_indices PROPERTIES TIMEOUT 120
  ENVIRONMENT "SCOLE_CONFIG_DIR=${SCOLE_SOURCE_DIR}/config")
