# voice: later
