# config targets
