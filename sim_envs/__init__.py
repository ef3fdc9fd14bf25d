"""MuJoCo environments of the paper (pure gymnasium, no LeRobot)."""
