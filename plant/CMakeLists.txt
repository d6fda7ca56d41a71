# plant
