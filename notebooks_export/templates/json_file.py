# A JSON file of the results folder, as written.
print(json.dumps(json.loads(Path({{JSON}}).read_text()), indent=2)[:20000])
