# placeholder until structure/ lands
