# daemon targets
