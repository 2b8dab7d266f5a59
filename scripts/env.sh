# Source me: the hydrotest environment for a machine without a ROS 2 install
# (.venv with the Jazzy wheels + the built workspace). DDS stays on loopback
# (set by the hydrotest_msgs environment hook unless you set the variables first).
_hydrotest_root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# shellcheck disable=SC1091
source "$_hydrotest_root/.venv/bin/activate"
export AMENT_PREFIX_PATH="$VIRTUAL_ENV"
# shellcheck disable=SC1091
source "$_hydrotest_root/install/setup.bash"
unset _hydrotest_root
