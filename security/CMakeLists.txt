# security: DDS Security material of a run (its CA, each participant's identity, the
# governance and the permissions from the topics each member's ports use), OpenSSL's libcrypto.
add_library(scole_security STATIC secure.cpp)
target_link_libraries(scole_security PUBLIC scole_dds PRIVATE scole_lockstep OpenSSL::Crypto)
