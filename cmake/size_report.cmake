message("size report stub")
