"""The simulator benchmark against a peer simulator."""
