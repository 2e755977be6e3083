"""dexlift: the Drake cell (models, scenarios, station, simulation) and the command line."""
