"""Serial bridge to servo and motor controllers, emulators, mock bridge."""
