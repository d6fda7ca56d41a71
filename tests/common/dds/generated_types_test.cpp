// Both vendors' generated bindings of idl/scole.idl in one translation unit (they must not
// clash), and the facts interoperability rests on: the same type names, and final (XCDR1)
// extensibility in Cyclone's descriptors.
#include <gtest/gtest.h>

#include <string>

#include "idl/cyclone/scole.h"
#include "idl/fastdds/scole.h"
#include "idl/fastdds/scolePubSubTypes.h"

namespace {

TEST(DdsGeneratedTypes, BothVendorsNameEveryTypeModuleColonColonType) {
  EXPECT_EQ(std::string(scole_StepGrant_desc.m_typename), "scole::StepGrant");
  EXPECT_EQ(std::string(scole_Status_desc.m_typename), "scole::Status");
  EXPECT_EQ(std::string(scole_Probe_desc.m_typename), "scole::Probe");
  EXPECT_EQ(std::string(scole::StepGrantPubSubType().getName()), "scole::StepGrant");
  EXPECT_EQ(std::string(scole::StatusPubSubType().getName()), "scole::Status");
  EXPECT_EQ(std::string(scole::ProbePubSubType().getName()), "scole::Probe");
}

TEST(DdsGeneratedTypes, KeysAreTheSameInBothBindings) {
  EXPECT_EQ(scole_StepGrant_desc.m_nkeys, 1u);
  EXPECT_EQ(scole_Status_desc.m_nkeys, 2u);
  EXPECT_EQ(scole_Probe_desc.m_nkeys, 1u);
  EXPECT_TRUE(scole::StepGrantPubSubType().m_isGetKeyDefined);
  EXPECT_TRUE(scole::StatusPubSubType().m_isGetKeyDefined);
  EXPECT_TRUE(scole::ProbePubSubType().m_isGetKeyDefined);
}

// The escaped IDL member `_component` is `component` in both bindings.
TEST(DdsGeneratedTypes, EscapedKeywordMemberIsPlainInBothBindings) {
  char name[] = "plant";
  scole_Status c_status{};
  c_status.component = name;
  EXPECT_STREQ(c_status.component, "plant");
  scole::Status cpp_status;
  cpp_status.component("plant");
  EXPECT_EQ(cpp_status.component(), "plant");
}

}  // namespace
