# invalid: perceptible given as one name
# field: perceptible
perceptible: contact
