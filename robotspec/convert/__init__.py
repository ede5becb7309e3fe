"""Writers between robotspec specs and URDF, and DH extraction from a URDF chain."""
