# sensors
