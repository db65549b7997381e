"""ghv_ros: software-in-the-loop setup for NDI adaptive flight control of hypersonic vehicles."""

__version__ = "0.1.0"
