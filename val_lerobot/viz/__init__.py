"""Looking at data: contact sheets (PNG) and rerun recordings (.rrd) of dataset episodes."""
