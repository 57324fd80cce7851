# hal targets
