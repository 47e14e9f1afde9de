"""Serial bridge to the robots' servo and motor controllers."""
