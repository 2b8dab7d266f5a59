"""hydrotest_model: pure Python model of a multi-axis servo-hydraulic test rig (no ROS imports)."""
from hydrotest_model.errors import RigFileError
from hydrotest_model.rig import Rig, load_rig, nominal_rig_path

__all__ = ['Rig', 'RigFileError', 'load_rig', 'nominal_rig_path']
