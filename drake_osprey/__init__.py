"""drake-osprey: the robust optimal output-tracking controller of Tanyer, Tatlicioglu and
Zergeroglu for the Osprey UAV, as Drake systems you can wire into your own diagrams."""

__version__ = "0.1.0"
