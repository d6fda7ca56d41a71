// Cyclone's encoding of the generated types. A separate translation unit: Cyclone's internal
// ddsi headers define PID_* macros that break Fast DDS's ParameterTypes.hpp when both are
// included in one file (the generated headers alone coexist; see generated_types_test.cpp).
#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsi/q_protocol.h>
#include <gtest/gtest.h>

#include "idl/cyclone/scole.h"

namespace {

// Cyclone must encode every type as XCDR1 (final): XCDR2 (appendable, mutable, optional) is
// not readable by Fast DDS 2.9. New types: add their descriptor here (and the IDL text check
// dds.idl_final_only covers every struct of the file).
TEST(DdsGeneratedTypes, CycloneEncodesEveryTypeAsFinalXcdr1) {
  for (const dds_topic_descriptor_t* d :
       {&scole_StepGrant_desc, &scole_Status_desc, &scole_Probe_desc}) {
    EXPECT_EQ(dds_stream_minimum_xcdr_version(d->m_ops), CDR_ENC_VERSION_1) << d->m_typename;
    enum ddsi_sertype_extensibility ext {};
    ASSERT_TRUE(dds_stream_extensibility(d->m_ops, &ext)) << d->m_typename;
    EXPECT_EQ(ext, DDSI_SERTYPE_EXT_FINAL) << d->m_typename;
  }
}

}  // namespace
