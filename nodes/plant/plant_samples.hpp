// The plant's samples: PlantState (plant -> sensors, recorder) and DesignModelSample (plant ->
// controllers, durable), converted bit-exactly to and from the plant's values, and the check
// a node runs on a PlantState it receives.
#pragma once

#include <string>

#include "common/dds/transport.hpp"
#include "controllers/controller.hpp"
#include "plant/dynamics.hpp"

namespace scole {

dds::PlantStateSample to_sample(const std::string& run_id, long long k, const PlantOutput& o);
PlantOutput from_sample(const dds::PlantStateSample& s);
// The same into objects kept from step to step (no allocation once sized).
void to_sample(const std::string& run_id, long long k, const PlantOutput& o,
               dds::PlantStateSample& s);
void from_sample(const dds::PlantStateSample& s, PlantOutput& o);
dds::DesignModelSampleData to_sample(const std::string& run_id, const DesignModel& d);
// Throws std::invalid_argument naming an inconsistent count or matrix.
DesignModel from_sample(const dds::DesignModelSampleData& s);

// "" or what is wrong with a PlantState of a model with `dof` degrees of freedom.
std::string check_plant_state(const dds::PlantStateSample& s, int dof);

}  // namespace scole
