"""What a study is: the case as parts (:mod:`stickslip.config.parts`), the TOML case file (reader,
writer, JSON Schema) and the built-in cases.
"""
