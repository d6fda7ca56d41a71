# scole_proof: proofs made with a run's secret (HMAC-SHA256, OpenSSL's libcrypto): the grants
# and the members' Status (common/lockstep), swap requests and replies (run/).
add_library(scole_proof STATIC proof.cpp)
target_link_libraries(scole_proof PUBLIC scole_includes PRIVATE OpenSSL::Crypto)
