# unit tests (being written)
