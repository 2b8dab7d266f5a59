"""hydrotest_bringup: graph runner, recorder/player, the hydrotest CLI and offline studies."""
