# actuators
