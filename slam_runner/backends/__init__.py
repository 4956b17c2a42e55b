"""The SLAM back-ends a run can drive, behind one protocol (base.py): the mimic and real RTAB-Map."""
